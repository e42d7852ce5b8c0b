#include "vdbmarch/engine/film/Camera.h"

#include <fmt/format.h>

#include <algorithm>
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

double framingDistance(const Vec3& lo, const Vec3& hi, const Vec3& axis, const Vec3& up, double fovDegrees, int width,
                       int height) {
    const Vec3 right = normalize(cross(axis * -1.0, up));
    const Vec3 trueUp = cross(right, axis * -1.0);
    const double tanX = std::tan(fovDegrees * kPi / 360.0), tanY = tanX * height / width;
    const Vec3 centre = (lo + hi) * 0.5;
    double d = 0;
    for (int c = 0; c < 8; ++c) {
        const Vec3 corner((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        const Vec3 o = corner - centre;
        const double x = dot(o, right), y = dot(o, trueUp), z = dot(o, axis);
        d = std::max({d, z + std::abs(x) / (0.9 * tanX), z + std::abs(y) / (0.9 * tanY)});
    }
    return d;
}

Camera Camera::resolve(CameraSpec& spec, const MediumGeometry& geometry) {
    Vec3 lo, hi;
    geometry.worldBounds(lo, hi);
    return resolve(spec, lo, hi);
}

Camera Camera::resolve(CameraSpec& spec, const Vec3& lo, const Vec3& hi) {
    // model.md §4: each default is derived from the medium alone, so a given lookat moves
    // only the aim, never the default eye (which stays on the view axis of the box centre).
    const Vec3 centre = (lo + hi) * 0.5;
    if (!spec.lookat) spec.lookat = centre;
    if (!spec.eye) {
        const Vec3 axis = defaultViewAxis(spec.up);
        spec.eye = centre + axis * framingDistance(lo, hi, axis, spec.up, spec.fov, spec.width, spec.height);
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
