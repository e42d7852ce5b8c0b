#pragma once
/// @file Camera.h
/// The pinhole camera of model.md §4 and its defaults framing the medium.
#include <array>
#include <cmath>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/RenderSettings.h"

namespace vdbmarch {

struct MediumGeometry;

/// @brief model.md §4's view-from axis b: +z, or −y for a Z-up scene (|up_z| > 0.9 |up|).
/// Inline: the scene check (pipeline/scene) needs it before any engine is loaded.
inline Vec3 defaultViewAxis(const Vec3& up) {
    return std::abs(up.z) > 0.9 * length(up) ? Vec3(0, -1, 0) : Vec3(0, 0, 1);
}

/// @brief model.md §4 (rev 3): the smallest distance along `axis` from the centre of the
/// box [lo, hi] at which its 8 corners project inside the central 90 % of the frame's
/// width and height, for a camera looking back along `axis` with `up`.
double framingDistance(const Vec3& lo, const Vec3& hi, const Vec3& axis, const Vec3& up, double fovDegrees, int width,
                       int height);

class Camera {
public:
    /// @brief Fills the unset eye/lookat of `spec` from the medium's world box and builds
    /// the camera; eye = lookat or up ∥ view is a usage error.
    static Camera resolve(CameraSpec& spec, const MediumGeometry& geometry);
    /// @brief The same for the world box [lo, hi].
    static Camera resolve(CameraSpec& spec, const Vec3& lo, const Vec3& hi);
    /// @brief The same with no medium (an empty grid, model.md §1 rev 3): the defaults frame
    /// the unit cube centred at the origin.
    static Camera resolveEmpty(CameraSpec& spec) { return resolve(spec, Vec3(-0.5, -0.5, -0.5), Vec3(0.5, 0.5, 0.5)); }

    Camera(const Vec3& eye, const Vec3& lookat, const Vec3& up, double fovDegrees, int width, int height);

    /// @brief Unit world direction through film position (px, py), pixels from the top left.
    Vec3 direction(double px, double py) const {
        const double sx = (2 * px / mWidth - 1) * mTanX;
        const double sy = (1 - 2 * py / mHeight) * mTanY;
        return normalize(mForward + mRight * sx + mUp * sy);
    }
    const Vec3& eye() const { return mEye; }
    int width() const { return mWidth; }
    /// @brief A pixel's width per unit distance at the image centre, in radians.
    double pixelAngle() const { return 2 * mTanX / mWidth; }
    int height() const { return mHeight; }

    /// @brief OpenEXR worldToCamera (row-vector convention, camera looks down +z, y up).
    std::array<float, 16> worldToCamera() const;
    /// @brief OpenEXR worldToNDC: (0,0) top left and (1,1) bottom right of the image.
    std::array<float, 16> worldToNDC() const;

private:
    Vec3 mEye, mForward, mRight, mUp;
    double mTanX, mTanY;
    int mWidth, mHeight;
};

}  // namespace vdbmarch
