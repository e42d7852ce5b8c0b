#pragma once
/// @file Ray.h
/// A ray in index space: x(t) = o + t·d. Because the index-to-world map is affine, t is
/// the same parameter as on the world ray (world units), so spans need no conversion.
#include <cmath>
#include <limits>

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

struct Ray {
    Vec3 o, d;
    Vec3 at(double t) const { return o + d * t; }
};

/// @brief Intersects [t0, t1] with the ray's parameter range inside the box [lo, hi];
/// false when empty. Axis-parallel rays are handled without dividing by zero.
inline bool clipToBox(const Ray& r, const Vec3& lo, const Vec3& hi, double& t0, double& t1) {
    for (int i = 0; i < 3; ++i) {
        const double o = r.o[i], d = r.d[i];
        if (d == 0) {
            if (o < lo[i] || o > hi[i]) return false;
            continue;
        }
        double a = (lo[i] - o) / d, b = (hi[i] - o) / d;
        if (a > b) std::swap(a, b);
        if (a > t0) t0 = a;
        if (b < t1) t1 = b;
        if (!(t0 <= t1)) return false;
    }
    return true;
}

}  // namespace vdbmarch
