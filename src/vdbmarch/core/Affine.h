#pragma once
/// @file Affine.h
/// An affine map x' = L·x + t in double precision (column-vector convention).
#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

struct Affine {
    double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    Vec3 t;

    Vec3 apply(const Vec3& p) const { return applyLinear(p) + t; }
    Vec3 applyLinear(const Vec3& v) const {
        return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
                m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
                m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
    }
    /// @brief Image of the i-th basis vector (a column of L).
    Vec3 column(int i) const { return {m[0][i], m[1][i], m[2][i]}; }
    double determinant() const;
    /// @brief The inverse map; the caller guarantees a non-singular L.
    Affine inverse() const;
};

}  // namespace vdbmarch
