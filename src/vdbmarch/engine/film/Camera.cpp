#include "vdbmarch/engine/film/Camera.h"

#include <fmt/format.h>

#include <cmath>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

namespace {
using Mat4 = std::array<std::array<double, 4>, 4>;

Mat4 multiply(const Mat4& a, const Mat4& b) {
    Mat4 r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 4; ++k) r[i][j] += a[i][k] * b[k][j];
    return r;
}

/// Imath multiplies row vectors: store the transpose of a column-vector matrix.
std::array<float, 16> rowVectorForm(const Mat4& m) {
    std::array<float, 16> out{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) out[r * 4 + c] = static_cast<float>(m[c][r]);
    return out;
}
/// World to camera space: x right, y up, z along the view (OpenEXR's convention).
Mat4 viewMatrix(const Vec3& right, const Vec3& up, const Vec3& forward, const Vec3& eye) {
    Mat4 v{};
    const Vec3 axes[3] = {right, up, forward};
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) v[r][c] = axes[r][c];
        v[r][3] = -dot(axes[r], eye);
    }
    v[3][3] = 1;
    return v;
}
}  // namespace

Camera Camera::resolve(CameraSpec& spec, const MediumGeometry& geometry) {
    Vec3 lo, hi;
    geometry.worldBounds(lo, hi);
    // model.md §4: each default is derived from the medium alone, so a given lookat moves
    // only the aim, never the default eye (which stays on +z of the box centre).
    const Vec3 centre = (lo + hi) * 0.5;
    if (!spec.lookat) spec.lookat = centre;
    if (!spec.eye) {
        const double r = 0.5 * length(hi - lo);
        const double tanX = std::tan(spec.fov * kPi / 360.0);
        const double fovY = 2 * std::atan(tanX * spec.height / spec.width);
        const double fovMin = std::min(spec.fov * kPi / 180.0, fovY);
        spec.eye = centre + Vec3(0, 0, 1) * (r / std::sin(fovMin / 2));
    }
    return Camera(*spec.eye, *spec.lookat, spec.up, spec.fov, spec.width, spec.height);
}

Camera::Camera(const Vec3& eye, const Vec3& lookat, const Vec3& up, double fovDegrees, int width, int height)
    : mEye(eye), mWidth(width), mHeight(height) {
    const Vec3 view = lookat - eye;
    if (!(length(view) > 0))
        throw usageError(fmt::format("camera eye and lookat are the same point ({}, {}, {})", eye.x, eye.y, eye.z));
    mForward = normalize(view);
    const Vec3 side = cross(mForward, up);
    if (!(length(side) > 1e-12 * length(up)))
        throw usageError(fmt::format("camera up ({}, {}, {}) is parallel to the view direction", up.x, up.y, up.z));
    mRight = normalize(side);
    mUp = cross(mRight, mForward);
    mTanX = std::tan(fovDegrees * kPi / 360.0);
    mTanY = mTanX * height / width;
}

std::array<float, 16> Camera::worldToCamera() const {
    return rowVectorForm(viewMatrix(mRight, mUp, mForward, mEye));
}

std::array<float, 16> Camera::worldToNDC() const {
    const Mat4 v = viewMatrix(mRight, mUp, mForward, mEye);
    // Perspective divide by camera z: ndc = (½ + ½ x/(z tanX), ½ − ½ y/(z tanY)).
    Mat4 p{};
    p[0][0] = 0.5 / mTanX;
    p[0][2] = 0.5;
    p[1][1] = -0.5 / mTanY;
    p[1][2] = 0.5;
    p[2][3] = 1;
    p[3][2] = 1;
    return rowVectorForm(multiply(p, v));
}

}  // namespace vdbmarch
