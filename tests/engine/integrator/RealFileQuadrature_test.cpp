/// @file RealFileQuadrature_test.cpp
/// Real files against an independent quadrature of model.md §5 written in the test: the
/// grid read with OpenVDB's own reader, sanitised and stripped of inactive values as §1
/// says, interpolated with OpenVDB's BoxSampler, and a few hundred camera rays of a pinhole
/// re-derived from §4 integrated with a fine midpoint rule — transmittance and every
/// shadow depth by the same rule. A renderer that lost or doubled a factor (2, π, 4π, a
/// voxel size) is far outside the bound; the bound is the two quadratures' measured
/// disagreement with margin.
#include <gtest/gtest.h>

#include <openvdb/io/File.h>
#include "vdbmarch/core/openvdb/Grids.h"
#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/Interpolation.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "support/ReferencePhase.h"
#include "support/ReferenceQuadrature.h"
#include "support/SharedData.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch {
namespace {

using openvdb::Vec3d;
using test::Quadrature;
using test::referenceDensity;

/// L (σs = 1, σa = 0, g = 0, the default light) and T of one camera ray.
void referenceRay(Quadrature& q, const Vec3d& eye, const Vec3d& w, const Vec3d& light, double E, double& L,
                  double& T) {
    const openvdb::math::Transform& xf = q.grid.transform();
    const Vec3d e = xf.worldToIndex(eye), wi = xf.worldToIndex(eye + w) - e, li = xf.worldToIndex(eye + light) - e;
    L = 0;
    T = 1;
    double t0, t1;
    if (!q.clip(e, wi, t0, t1)) return;
    const int n = int(std::ceil((t1 - t0) / q.voxel * 8));  // 8 points a voxel
    const double h = (t1 - t0) / n, p = 1 / (4 * test::kPiRef);
    double tau = 0;
    for (int k = 0; k < n; ++k) {
        const Vec3d x = e + wi * (t0 + (k + 0.5) * h);
        const double dx = q.d(x);
        const double tauHalf = tau + 0.5 * h * dx;  // T(0, t) at the midpoint
        if (dx > 0) {
            double s0, s1;
            const double tl = q.clip(x, li, s0, s1) ? q.depth(x, li, 0, s1, 4) : 0;
            L += std::exp(-tauHalf) * dx * p * E * std::exp(-tl) * h;
        }
        tau += h * dx;
    }
    T = std::exp(-tau);
}

struct RealFile {
    const char* file;
    const char* grid;
    int index;
};

TEST(RealFileQuadrature, PixelsMatchAnIndependentQuadratureOfTheModel) {
    const RealFile files[] = {
        {"houdini15_fog_sphere_filever223.vdb", "density", 0},
        {"houdini20.5_three_grids_same_name_density.vdb", "density", 2},
        {"blender_mantaflow_smoke_lib8_24grids_0001.vdb", "density", 0},
        {"openvdb7_double_precision_dense_smoke.vdb", "density", 0},
        {"openvdb_sample_smoke1_houdini_lib1.1.vdb", "density", 0},
    };
    int checked = 0;
    for (const RealFile& f : files) {
        const std::string path = std::string(VDBMARCH_SHARED_VDB_DIR) + "/" + f.file;
        if (!std::filesystem::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data file not found: " << path;
        const openvdb::FloatGrid::Ptr grid = referenceDensity(path, f.grid, f.index);
        ASSERT_TRUE(grid) << f.file;
        Quadrature q(*grid);
        // A camera of our own: 2.2 box diagonals in front of M's world centre, seen along −z.
        const Vec3d c = grid->transform().indexToWorld((q.lo + q.hi) * 0.5);
        const double diag = (grid->transform().indexToWorld(q.hi) - grid->transform().indexToWorld(q.lo)).length();
        const Vec3d eye = c + Vec3d(0.1, 0.2, 1.0).unit() * 1.4 * diag;
        const int W = 20, H = 12;
        const double fov = 40;
        RenderSettings s;
        s.camera.eye = Vec3(eye.x(), eye.y(), eye.z());
        s.camera.lookat = Vec3(c.x(), c.y(), c.z());
        s.camera.fov = fov;
        s.camera.width = W;
        s.camera.height = H;
        s.render.step = 0.25;
        s.render.min_transmittance = 0;
        s.render.light_cache = LightCacheMode::Off;
        RenderOptions o;
        o.threads = 2;
        const LoadedVolume v = loadVolume(path, f.index ? std::string(f.grid) + "[" + std::to_string(f.index) + "]" : "",
                                          Interpolation::Trilinear);
        const Image img = renderImage(s, *v.medium, o).image;

        const Vec3d fwd = (c - eye).unit(), right = fwd.cross(Vec3d(0, 1, 0)).unit(), up = right.cross(fwd);
        const double tx = std::tan(fov * test::kPiRef / 360), ty = tx * H / W;
        const Vec3d light = Vec3d(0.3, 0.8, 0.52).unit();
        double num = 0, den = 0, sumA = 0, sumB = 0, sumAlphaA = 0, sumAlphaB = 0;
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i) {
                const Vec3d w = (fwd + right * ((2 * (i + 0.5) / W - 1) * tx) + up * ((1 - 2 * (j + 0.5) / H) * ty)).unit();
                double L, T;
                referenceRay(q, eye, w, light, 3.0, L, T);
                const float* px = img.pixel(i, j);
                for (int k = 0; k < 3; ++k) {
                    num += (px[k] - L) * (px[k] - L);
                    den += L * L;
                    sumA += px[k];
                    sumB += L;
                }
                sumAlphaA += px[3];
                sumAlphaB += 1 - T;
            }
        const double rmse = std::sqrt(num / den), mean = sumA / sumB - 1, alpha = sumAlphaA / sumAlphaB - 1;
        std::printf("%-48s relative RMSE %.4f, mean %+.4f, alpha mean %+.4f\n", f.file, rmse, mean, alpha);
        // Measured (2026-12-20): RMSE <= 0.0009, |mean| <= 0.0005, |alpha| <= 0.0005 over the
        // five files; the bounds leave about 5x for the camera step's jitter.
        EXPECT_LT(std::abs(mean), 0.003) << f.file;
        EXPECT_LT(std::abs(alpha), 0.002) << f.file;
        EXPECT_LT(rmse, 0.005) << f.file;
        ++checked;
    }
    EXPECT_EQ(checked, 5);
}

}  // namespace
}  // namespace vdbmarch
