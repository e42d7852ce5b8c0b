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
    std::vector<std::string> used;
    for (const RealFile& f : files) used.push_back(f.file);
    if (!test::sharedVdbNames().empty()) {
        EXPECT_TRUE(test::accountsForEverySharedFile(used, test::sharedFilesWithoutFog()));
    }
    int checked = 0;
    for (const RealFile& f : files) {
        const std::string path = std::string(VDBMARCH_SHARED_VDB_DIR) + "/" + f.file;
        if (!std::filesystem::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data file not found: " << path;
        const openvdb::FloatGrid::Ptr grid = referenceDensity(path, f.grid, f.index);
        ASSERT_TRUE(grid) << f.file;
        Quadrature q(*grid);
        const test::ReferenceCamera cam(grid->transform().indexToWorld((q.lo + q.hi) * 0.5),
                                        (grid->transform().indexToWorld(q.hi) - grid->transform().indexToWorld(q.lo)).length());
        RenderSettings s;
        cam.apply(s);
        s.render.step = 0.25;
        s.render.min_transmittance = 0;
        s.render.light_cache = LightCacheMode::Off;
        RenderOptions o;
        o.threads = 2;
        const LoadedVolume v = loadVolume(path, f.index ? std::string(f.grid) + "[" + std::to_string(f.index) + "]" : "",
                                          Interpolation::Trilinear);
        const Image img = renderImage(s, *v.medium, o).image;

        const Vec3d light = Vec3d(0.3, 0.8, 0.52).unit();
        test::ImageVsReference cmp;
        for (int j = 0; j < cam.H; ++j)
            for (int i = 0; i < cam.W; ++i) {
                double L, T;
                referenceRay(q, cam.eye, cam.ray(i, j), light, 3.0, L, T);
                cmp.add(img.pixel(i, j), L, T);
            }
        const double rmse = cmp.rmse(), mean = cmp.mean(), alpha = cmp.alphaMean();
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
