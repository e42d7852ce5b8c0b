// The pinhole camera of model.md §4: defaults, pixel directions, strata and matrices.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/film/Camera.h"
#include "vdbmarch/engine/medium/Phase.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

MediumGeometry unitGeometry() {
    MediumGeometry g;
    g.activeLo = {0, 0, 0};
    g.activeHi = {8, 4, 2};
    g.setSupport(Interpolation::Trilinear);  // M = [-1, 9] x [-1, 5] x [-1, 3]
    g.indexToWorld.m[0][0] = g.indexToWorld.m[1][1] = g.indexToWorld.m[2][2] = 0.5;
    g.indexToWorld.t = Vec3(1, 2, 3);
    g.worldToIndex = g.indexToWorld.inverse();
    return g;
}

/// Where world point p lands in the frame, in units of the half-frame: (−1, −1) to (1, 1)
/// (a pinhole written here: camera axes from eye, lookat and up as model.md §4 says).
std::array<double, 2> frameCoords(const Vec3& eye, const Vec3& lookat, const Vec3& up, double fov, int w, int h,
                                  const Vec3& p) {
    const Vec3 f = normalize(lookat - eye), r = normalize(cross(f, up)), u = cross(r, f);
    const Vec3 d = p - eye;
    const double tanX = std::tan(fov * kPi / 360), tanY = tanX * h / w;
    return {dot(d, r) / dot(d, f) / tanX, dot(d, u) / dot(d, f) / tanY};
}

/// The largest |frame coordinate| of B's 8 corners: 0.9 when the medium fills the central 90 %.
double widestCorner(const CameraSpec& spec, const Vec3& lo, const Vec3& hi) {
    double widest = 0;
    for (int c = 0; c < 8; ++c) {
        const Vec3 p((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        const auto xy = frameCoords(*spec.eye, *spec.lookat, spec.up, spec.fov, spec.width, spec.height, p);
        widest = std::max({widest, std::abs(xy[0]), std::abs(xy[1])});
    }
    return widest;
}

TEST(Camera, DefaultsFrameTheMediumInTheCentral90Percent) {
    CameraSpec spec;
    const Camera cam = Camera::resolve(spec, unitGeometry());
    // B = [0.5, 5.5] x [1.5, 4.5] x [2.5, 4.5]: centre (3, 3, 3.5), half sizes (2.5, 1.5, 1).
    EXPECT_EQ(*spec.lookat, Vec3(3, 3, 3.5));
    const double tanX = std::tan(20 * kPi / 180), tanY = tanX * 360 / 640;
    // model.md §4 rev 3: D = max over corners of z + |x| / (0.9 tan) per axis; here the
    // height binds (1.5 / tanY > 2.5 / tanX).
    EXPECT_NEAR(spec.eye->z - 3.5, 1 + 1.5 / (0.9 * tanY), 1e-12);
    EXPECT_EQ(spec.eye->x, 3);
    EXPECT_EQ(spec.eye->y, 3);
    EXPECT_NEAR(widestCorner(spec, Vec3(0.5, 1.5, 2.5), Vec3(5.5, 4.5, 4.5)), 0.9, 1e-12);
    EXPECT_EQ(cam.width(), 640);
}

TEST(Camera, ZUpScenesAreSeenFromTheFront) {
    // |up_z| > 0.9 |up|: the view-from axis is −y, and up (0, 0, 1) is no longer refused.
    for (const Vec3 up : {Vec3(0, 0, 1), Vec3(0.1, 0, -1)}) {
        CameraSpec spec;
        spec.up = up;
        Camera::resolve(spec, unitGeometry());
        EXPECT_EQ(spec.eye->x, 3);
        EXPECT_EQ(spec.eye->z, 3.5);
        EXPECT_LT(spec.eye->y, 3);
        EXPECT_NEAR(widestCorner(spec, Vec3(0.5, 1.5, 2.5), Vec3(5.5, 4.5, 4.5)), 0.9, 1e-12);
    }
    CameraSpec tilted;
    tilted.up = Vec3(0, 1, 2);  // |up_z| = 0.894 |up|: still from +z
    Camera::resolve(tilted, unitGeometry());
    EXPECT_GT(tilted.eye->z, 4.5);
    EXPECT_EQ(tilted.eye->y, 3);
}

TEST(Camera, GivenFieldsReplaceOnlyTheirDefault) {
    CameraSpec spec;
    spec.lookat = Vec3(0, 0, 0);
    spec.fov = 60;
    spec.width = 100;
    spec.height = 100;
    Camera::resolve(spec, unitGeometry());
    // The default eye stays c + D·(0, 0, 1) around the box centre c = (3, 3, 3.5), whatever
    // lookat says (model.md §4: a given field replaces only its own default); the width
    // binds at a square frame.
    EXPECT_EQ(*spec.lookat, Vec3(0, 0, 0));
    EXPECT_EQ(spec.eye->x, 3);
    EXPECT_EQ(spec.eye->y, 3);
    EXPECT_NEAR(spec.eye->z, 3.5 + 1 + 2.5 / (0.9 * std::tan(30 * kPi / 180)), 1e-12);
}

TEST(Camera, GivenEyeKeepsTheDefaultLookat) {
    CameraSpec spec;
    spec.eye = Vec3(10, 3, 3.5);
    Camera::resolve(spec, unitGeometry());
    EXPECT_EQ(*spec.lookat, Vec3(3, 3, 3.5));
    EXPECT_EQ(*spec.eye, Vec3(10, 3, 3.5));
}

TEST(Camera, LookatOnlyWithUpAlongTheDerivedViewIsAUsageError) {
    // With only lookat given, the view is lookat − (c + D·z), known only once the medium
    // is: an up along it must still be refused, by the resolved camera.
    CameraSpec spec;
    spec.lookat = Vec3(3, -100, 3.5);
    const double tanY = std::tan(20 * kPi / 180) * 360 / 640;
    const Vec3 eye(3, 3, 3.5 + 1 + 1.5 / (0.9 * tanY));
    spec.up = *spec.lookat - eye;
    try {
        Camera::resolve(spec, unitGeometry());
        FAIL() << "up parallel to the view was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
    }
}

TEST(Camera, FovIsHorizontalAcrossOuterPixelEdges) {
    const Camera cam(Vec3(0, 0, 0), Vec3(0, 0, -1), Vec3(0, 1, 0), 90, 200, 100);
    const Vec3 left = cam.direction(0, 50), right = cam.direction(200, 50), top = cam.direction(100, 0);
    EXPECT_NEAR(std::acos(dot(left, right)), kPi / 2, 1e-12);
    EXPECT_LT(left.x, 0);  // +i toward camera right
    EXPECT_GT(top.y, 0);   // j = 0 is the top row
    EXPECT_NEAR(top.y / -top.z, 0.5, 1e-12);  // square pixels: tan(fov_y/2) = H/W
}

TEST(Camera, DegenerateViewsAreUsageErrors) {
    try {
        Camera(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(0, 1, 0), 40, 10, 10);
        FAIL();
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
    }
    EXPECT_THROW(Camera(Vec3(0, 0, 0), Vec3(0, 5, 0), Vec3(0, 1, 0), 40, 10, 10), Error);
}

TEST(Camera, ExrMatricesMapWorldPointsToCameraAndNdc) {
    const Camera cam(Vec3(1, 2, 3), Vec3(1, 2, -7), Vec3(0, 1, 0), 90, 200, 100);
    auto apply = [](const std::array<float, 16>& m, const Vec3& p) {  // row vector p·M
        double out[4];
        for (int c = 0; c < 4; ++c) out[c] = p.x * m[c] + p.y * m[4 + c] + p.z * m[8 + c] + m[12 + c];
        return std::array<double, 4>{out[0], out[1], out[2], out[3]};
    };
    const auto c = apply(cam.worldToCamera(), Vec3(1, 2, -2));
    EXPECT_NEAR(c[2], 5, 1e-6);  // five units in front of the camera, +z forward
    // The point seen through film position (px, py) lands at NDC (px / W, py / H).
    const Vec3 p = cam.eye() + cam.direction(150, 20) * 7.0;
    const auto n = apply(cam.worldToNDC(), p);
    EXPECT_NEAR(n[0] / n[3], 0.75, 1e-6);
    EXPECT_NEAR(n[1] / n[3], 0.2, 1e-6);
}

TEST(Strata, RowsAreTheLargestDivisorUpToTheSquareRoot) {
    int rows, cols;
    const int cases[][3] = {{1, 1, 1}, {2, 1, 2}, {4, 2, 2}, {6, 2, 3}, {7, 1, 7}, {12, 3, 4}, {64, 8, 8}};
    for (const auto& c : cases) {
        strata(c[0], rows, cols);
        EXPECT_EQ(rows, c[1]) << c[0];
        EXPECT_EQ(cols, c[2]) << c[0];
    }
}

}  // namespace
}  // namespace vdbmarch
