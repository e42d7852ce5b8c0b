#include "vdbmarch/pipeline/io/openvdb/layout/LinearMap.h"

#include <fmt/format.h>

#include <cmath>

namespace vdbmarch::vdbfile {

namespace {

bool isAffine(const std::string& t) { return t == "AffineMap" || t == "UnitaryMap"; }
bool isScale(const std::string& t) { return t == "ScaleMap" || t == "UniformScaleMap"; }
bool isScaleTranslate(const std::string& t) { return t == "ScaleTranslateMap" || t == "UniformScaleTranslateMap"; }

}  // namespace

double determinant3(const std::array<std::array<double, 4>, 4>& m) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

bool LinearMap::keeps(const std::string& t) {
    return isAffine(t) || isScale(t) || isScaleTranslate(t) || t == "TranslationMap";
}

LinearMap::LinearMap(const std::string& t, const std::array<double, 18>& fields)
    : mKind(isAffine(t) ? Kind::Affine : isScale(t) ? Kind::Scale : isScaleTranslate(t) ? Kind::ScaleTranslate
                                                                                       : Kind::Translation),
      mF(fields) {}

// The field layouts are those the maps write (VdbLayout.cpp's checkMapFields): an affine
// map's 4×4 matrix row by row; a scale map's scale, voxel size, then derived fields; a
// scale-translate map's translation first.
Vec3d LinearMap::apply(const Vec3d& p) const {
    switch (mKind) {
    case Kind::Affine:
        return {p[0] * mF[0] + p[1] * mF[4] + p[2] * mF[8] + mF[12], p[0] * mF[1] + p[1] * mF[5] + p[2] * mF[9] + mF[13],
                p[0] * mF[2] + p[1] * mF[6] + p[2] * mF[10] + mF[14]};
    case Kind::Scale: return {p[0] * mF[0], p[1] * mF[1], p[2] * mF[2]};
    case Kind::ScaleTranslate: return {p[0] * mF[3] + mF[0], p[1] * mF[4] + mF[1], p[2] * mF[5] + mF[2]};
    case Kind::Translation: break;
    }
    return {p[0] + mF[0], p[1] + mF[1], p[2] + mF[2]};
}

Vec3d LinearMap::voxelSize() const {
    switch (mKind) {
    case Kind::Affine: {
        const Vec3d o = apply({0, 0, 0});
        Vec3d out{};
        for (int a = 0; a < 3; ++a) {
            Vec3d e{0, 0, 0};
            e[a] = 1;
            const Vec3d d = apply(e);
            out[a] = std::sqrt((d[0] - o[0]) * (d[0] - o[0]) + (d[1] - o[1]) * (d[1] - o[1]) + (d[2] - o[2]) * (d[2] - o[2]));
        }
        return out;
    }
    case Kind::Scale: return {mF[3], mF[4], mF[5]};
    case Kind::ScaleTranslate: return {mF[6], mF[7], mF[8]};
    case Kind::Translation: break;
    }
    return {1, 1, 1};
}

std::array<std::array<double, 4>, 4> LinearMap::matrix() const {
    std::array<std::array<double, 4>, 4> m{};
    if (mKind == Kind::Affine) {
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) m[r][c] = mF[4 * r + c];
        return m;
    }
    const Vec3d o = apply({0, 0, 0});
    for (int a = 0; a < 3; ++a) {
        Vec3d e{0, 0, 0};
        e[a] = 1;
        const Vec3d d = apply(e);
        for (int c = 0; c < 3; ++c) m[a][c] = d[c] - o[c];
        m[3][a] = o[a];
    }
    m[3][3] = 1;
    return m;
}

bool LinearMap::openVdbRefuses() const {
    // AffineMap::updateAcceleration: |det| < 3 · math::Tolerance<double> (1e-15).
    return mKind == Kind::Affine && !(std::abs(determinant3(matrix())) >= 3e-15);
}

std::string transformProblem(const std::array<std::array<double, 4>, 4>& m) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (!std::isfinite(m[r][c]) || std::abs(m[r][c]) > 1e15)
                return fmt::format("matrix entry ({}, {}) is {:g} (finite and at most 1e15 expected)", r, c, m[r][c]);
    double len[3];
    for (int a = 0; a < 3; ++a) {
        len[a] = std::sqrt(m[a][0] * m[a][0] + m[a][1] * m[a][1] + m[a][2] * m[a][2]);
        if (!(len[a] >= 1e-15)) return fmt::format("voxel size {:g} along axis {}", len[a], a);
    }
    const double det = determinant3(m);
    if (!(std::abs(det) >= 1e-9 * len[0] * len[1] * len[2]))
        return fmt::format("it is (nearly) singular (determinant {:g})", det);
    return "";
}

}  // namespace vdbmarch::vdbfile
