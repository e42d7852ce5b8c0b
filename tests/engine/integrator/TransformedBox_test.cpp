/// @file TransformedBox_test.cpp
/// Voxel size, rotation, shear, non-uniform scale, mirroring and offsets checked against
/// the physics, not against the renderer itself: the homogeneous box of Radiometry_test,
/// placed by such transforms, rendered through the product and compared with
///   - nearest: the closed form of support/ReferenceBox.h, in the box's index space;
///   - trilinear: an independent quadrature of the analytic interpolant of a box of
///     equal voxels, d = f(x) f(y) f(z) with f the 1-voxel ramps of model.md §1 (exact
///     Gauss–Legendre per polynomial piece for every optical depth, 8-point rules on
///     fine sub-intervals for the camera integral).
#include <gtest/gtest.h>

#include <openvdb/math/Mat4.h>
#include <openvdb/math/Transform.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "support/ReferenceBox.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

using openvdb::math::Mat4d;
using test::BoxLight;
using test::WorldToIndex;

constexpr int kN = 11;  // voxels [0, 11]^3

/// An index-to-world affine map: rows are OpenVDB's (row-vector) convention.
struct Placement {
    const char* name;
    Mat4d indexToWorld;
};

Mat4d rotation(double ax, double ay, double az) {
    Mat4d m = Mat4d::identity();
    m.preRotate(openvdb::math::X_AXIS, ax);
    m.preRotate(openvdb::math::Y_AXIS, ay);
    m.preRotate(openvdb::math::Z_AXIS, az);
    return m;
}

std::vector<Placement> placements() {
    std::vector<Placement> out;
    {  // non-uniform voxels, rotated, offset
        Mat4d m = Mat4d::identity();
        m.preScale(openvdb::Vec3d(0.05, 0.08, 0.11));
        m = m * rotation(0.4, -0.7, 1.1);
        m.postTranslate(openvdb::Vec3d(1.3, -0.7, 2.1));
        out.push_back({"scaled, rotated, offset", m});
    }
    {  // sheared and mirrored (negative determinant)
        Mat4d m = Mat4d::identity();
        m.preScale(openvdb::Vec3d(0.07, -0.06, 0.09));
        Mat4d shear = Mat4d::identity();
        shear(1, 0) = 0.35;  // index y leans into world x
        shear(2, 1) = -0.2;
        m = m * shear * rotation(-0.3, 0.2, 0.5);
        m.postTranslate(openvdb::Vec3d(-0.4, 0.9, -1.6));
        out.push_back({"sheared, mirrored", m});
    }
    return out;
}

/// OpenVDB's rows: world = index · A + t, so index = (world − t) · A⁻¹.
WorldToIndex inverseOf(const Mat4d& indexToWorld) {
    const Mat4d inv = indexToWorld.inverse();
    WorldToIndex w;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) w.m[c][r] = inv(r, c);
    w.offset = Vec3(indexToWorld(3, 0), indexToWorld(3, 1), indexToWorld(3, 2));
    return w;
}

Vec3 toWorld(const Mat4d& m, const Vec3& i) {
    const openvdb::Vec3d p = m.transform(openvdb::Vec3d(i.x, i.y, i.z));
    return Vec3(p.x(), p.y(), p.z());
}

// ---- the trilinear reference: d(i) = f(x) f(y) f(z) of index coordinates

double ramp(double u) {
    if (u <= -1 || u >= kN + 1) return 0;
    if (u < 0) return u + 1;
    if (u > kN) return kN + 1 - u;
    return 1;
}
double density(const Vec3& i) { return ramp(i.x) * ramp(i.y) * ramp(i.z); }

/// Parameters in (s0, s1) where the line p + s·d crosses a plane of f's pieces.
std::vector<double> pieces(const Vec3& p, const Vec3& d, double s0, double s1) {
    std::vector<double> cuts = {s0, s1};
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) continue;
        for (double plane : {-1.0, 0.0, double(kN), double(kN + 1)}) {
            const double s = (plane - p[a]) / d[a];
            if (s > s0 && s < s1) cuts.push_back(s);
        }
    }
    std::sort(cuts.begin(), cuts.end());
    return cuts;
}

/// ∫ d along p + s·d (index space, s in world units) over [s0, s1]: d is a cubic on each
/// piece, so 2-point Gauss–Legendre per piece is exact.
double depth(const Vec3& p, const Vec3& dir, double s0, double s1) {
    const std::vector<double> cuts = pieces(p, dir, s0, s1);
    const double x = 0.5 / std::sqrt(3.0);
    double sum = 0;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        const double a = cuts[k], b = cuts[k + 1], mid = 0.5 * (a + b), half = b - a;
        sum += 0.5 * half * (density(p + dir * (mid - x * half)) + density(p + dir * (mid + x * half)));
    }
    return sum;
}

/// Where p + s·d leaves the support [−1, kN + 1]³ (s ≥ 0); 0 if it never is inside.
double exitOf(const Vec3& p, const Vec3& d) {
    double s1 = 1e300;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) continue;
        const double s = ((d[a] > 0 ? kN + 1 : -1) - p[a]) / d[a];
        s1 = std::min(s1, s);
    }
    return std::max(s1, 0.0);
}

void trilinearRay(const Vec3& eyeWorld, const Vec3& w, const WorldToIndex& map, const Rgb& sigmaT,
                  const Rgb& sigmaS, double g, const std::vector<BoxLight>& lights, Rgb& L, Rgb& T) {
    L = Rgb(0.0);
    T = Rgb(1.0);
    const Vec3 e = map.point(eyeWorld), wi = map.dir(w);
    double t0 = 0, t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
        if (wi[a] == 0) continue;
        double ta = (-1 - e[a]) / wi[a], tb = (kN + 1 - e[a]) / wi[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (!(t1 > t0)) return;
    // 8-point Gauss–Legendre on 24 sub-intervals of each piece; τ(0, t) exact between nodes.
    static const double xs[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    static const double ws[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    const std::vector<double> cuts = pieces(e, wi, t0, t1);
    double tau = 0, at = t0;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
        const int sub = 24;
        const double len = (cuts[k + 1] - cuts[k]) / sub;
        for (int s = 0; s < sub; ++s) {
            const double a = cuts[k] + s * len, mid = a + 0.5 * len;
            std::vector<std::pair<double, double>> nodes;
            for (int n = 0; n < 4; ++n) {
                nodes.push_back({mid - 0.5 * len * xs[3 - n], ws[3 - n]});
            }
            for (int n = 0; n < 4; ++n) nodes.push_back({mid + 0.5 * len * xs[n], ws[n]});
            for (const auto& [t, weight] : nodes) {
                tau += depth(e, wi, at, t);
                at = t;
                const Vec3 x = e + wi * t;
                const double d = density(x);
                for (const BoxLight& l : lights) {
                    const Vec3 li = map.dir(l.dir);
                    const double tl = depth(x, li, 0, exitOf(x, li));
                    const double p = test::hgReference(g, dot(l.dir, w));
                    for (int c = 0; c < 3; ++c)
                        L[c] += 0.5 * len * weight * std::exp(-sigmaT[c] * tau) * sigmaS[c] * d * p * l.E[c] *
                                std::exp(-sigmaT[c] * tl);
                }
            }
        }
    }
    tau += depth(e, wi, at, t1);
    for (int c = 0; c < 3; ++c) T[c] = std::exp(-sigmaT[c] * tau);
}

struct Result {
    double meanRatio[4];
    double relRmse;
};

Result compare(const Placement& pl, Interpolation interp) {
    auto grid = test::makeBox({0, 0, 0}, {kN, kN, kN}, 1.0f);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(pl.indexToWorld));
    const LoadedVolume v = test::loadThroughFile(grid, std::string("transformed-box-") +
                                                           (interp == Interpolation::Nearest ? "n" : "t") + ".vdb",
                                                 interp);
    const Vec3 centre = toWorld(pl.indexToWorld, Vec3(kN / 2.0, kN / 2.0, kN / 2.0));
    const Vec3 eye = centre + Vec3(0.25, 0.35, 2.6), lookat = centre;
    const int W = 40, H = 30, spp = 4;
    const double fov = 32;
    const Rgb sigmaA(0.3, 0.1, 0.6), sigmaS(2.5, 4.0, 1.5);
    const double g = 0.3;
    const std::vector<BoxLight> lights = {{normalize(Vec3(0.3, 0.8, 0.52)), Rgb(3.0)},
                                          {normalize(Vec3(-0.7, -0.2, 0.5)), Rgb(0.5, 1.0, 2.0)}};
    RenderSettings s;
    s.camera.eye = eye;
    s.camera.lookat = lookat;
    s.camera.fov = fov;
    s.camera.width = W;
    s.camera.height = H;
    s.medium.sigma_a = sigmaA;
    s.medium.sigma_s = sigmaS;
    s.medium.g = g;
    s.lights.clear();
    for (const BoxLight& l : lights) s.lights.push_back(DirectionalLightSpec{l.dir, l.E});
    s.render.step = 0.1;
    s.render.spp = spp;
    s.render.interpolation = interp;
    s.render.min_transmittance = 0;
    s.render.light_cache = LightCacheMode::Off;
    RenderOptions o;
    o.threads = 2;
    const Image img = renderImage(s, *v.medium, o).image;

    // The pinhole of model.md §4, re-derived.
    const WorldToIndex map = inverseOf(pl.indexToWorld);
    const Vec3 fwd = normalize(lookat - eye), right = normalize(cross(fwd, Vec3(0, 1, 0))), up = cross(right, fwd);
    const double tx = std::tan(fov * test::kPiRef / 360), ty = tx * H / W;
    const Rgb sigmaT = sigmaA + sigmaS;
    std::vector<double> ref(img.values.size(), 0.0);
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i)
            for (int k = 0; k < spp; ++k) {
                const double px = i + ((k % 2) + 0.5) / 2, py = j + ((k / 2) + 0.5) / 2;
                const Vec3 w = normalize(fwd + right * ((2 * px / W - 1) * tx) + up * ((1 - 2 * py / H) * ty));
                Rgb L, T;
                if (interp == Interpolation::Nearest)
                    test::boxRay(eye, w, -0.5, kN + 0.5, 1.0, sigmaA, sigmaS, g, lights, L, T, map);
                else
                    trilinearRay(eye, w, map, sigmaT, sigmaS, g, lights, L, T);
                double* out = &ref[(std::size_t(j) * W + i) * 4];
                for (int c = 0; c < 3; ++c) out[c] += L[c] / spp;
                out[3] += (1 - (T[0] + T[1] + T[2]) / 3) / spp;
            }
    Result r{};
    double num = 0, den = 0;
    for (int c = 0; c < 4; ++c) {
        double a = 0, b = 0;
        for (std::size_t i = c; i < ref.size(); i += 4) {
            a += img.values[i];
            b += ref[i];
            if (c < 3) {
                num += (img.values[i] - ref[i]) * (img.values[i] - ref[i]);
                den += ref[i] * ref[i];
            }
        }
        r.meanRatio[c] = a / b;
    }
    r.relRmse = std::sqrt(num / den);
    std::printf("%-24s %-9s mean ratio R %.5f G %.5f B %.5f A %.5f, relative RMSE %.4f\n", pl.name,
                interp == Interpolation::Nearest ? "nearest" : "trilinear", r.meanRatio[0], r.meanRatio[1],
                r.meanRatio[2], r.meanRatio[3], r.relRmse);
    return r;
}

// The only error left is the camera step (0.1 voxel of the smallest edge, jittered):
// the bounds are a few times what was measured, where a wrong axis, a transposed matrix,
// a voxel size taken from the wrong edge or a lost mirror is off by 10 % or more.
void expectAgrees(const Result& r) {
    // Measured (2026-12-20): |mean ratio - 1| <= 1.7e-4, relative RMSE <= 0.0039 (nearest).
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(r.meanRatio[c], 1.0, 1e-3) << "channel " << c;
    EXPECT_LT(r.relRmse, 0.01);
}

TEST(TransformedBox, NearestMatchesTheClosedFormUnderAnyAffineMap) {
    for (const Placement& pl : placements()) expectAgrees(compare(pl, Interpolation::Nearest));
}

TEST(TransformedBox, TrilinearMatchesAnIndependentQuadratureUnderAnyAffineMap) {
    for (const Placement& pl : placements()) expectAgrees(compare(pl, Interpolation::Trilinear));
}

}  // namespace
}  // namespace vdbmarch
