/// @file Interpolant_test.cpp
/// The density the estimators integrate, and the box they clip rays to, checked against
/// code that is not the product's: OpenVDB's own samplers (BoxSampler for trilinear,
/// PointSampler for nearest) at random points in and around a field, and a slab test
/// written here from the definition of the box M (model.md §1).
#include <gtest/gtest.h>

#include <openvdb/tools/Interpolation.h>

#include <cmath>
#include <limits>
#include <random>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/Densify.h"
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "support/LoadedFields.h"

namespace vdbmarch {
namespace {

/// 10³ random voxels in [0, 2] across a leaf border, a quarter of them left inactive.
openvdb::FloatGrid::Ptr randomField() {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> value(0.0f, 2.0f);
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    auto acc = grid->getAccessor();
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j)
            for (int k = 0; k < 10; ++k)
                if (const float v = value(rng); v > 0.5f) acc.setValue(openvdb::Coord(i + 3, j - 5, k + 2), v);
    return grid;
}

template <typename OvdbSampler>
void expectSamplerAgrees(Interpolation interp, const char* file) {
    const auto grid = randomField();
    const LoadedVolume v = test::loadThroughFile(grid, file, interp);
    auto sparse = test::sparseOf(v).sampler();
    auto dense = densify(test::sparseOf(v));
    auto denseSampler = dense->sampler();
    std::mt19937 rng(5);
    // Points over the field and a margin of two voxels around it (index space).
    std::uniform_real_distribution<double> x(0.0, 15.0), y(-8.0, 7.0), z(-1.0, 14.0);
    double worst = 0;
    for (int n = 0; n < 100000; ++n) {
        const Vec3 p(x(rng), y(rng), z(rng));
        const double ref = OvdbSampler::sample(grid->tree(), openvdb::Vec3d(p.x, p.y, p.z));
        worst = std::max({worst, std::abs(sparse.density(p) - ref), std::abs(denseSampler.density(p) - ref)});
    }
    std::printf("%s: worst |product - OpenVDB sampler| over 1e5 points %.3e\n", file, worst);
    EXPECT_LT(worst, 1e-6);  // float voxels; the product interpolates in double
}

TEST(Interpolant, TrilinearEqualsOpenVdbsBoxSampler) {
    expectSamplerAgrees<openvdb::tools::BoxSampler>(Interpolation::Trilinear, "interp-box.vdb");
}

TEST(Interpolant, NearestEqualsOpenVdbsPointSampler) {
    expectSamplerAgrees<openvdb::tools::PointSampler>(Interpolation::Nearest, "interp-point.vdb");
}

/// The slab test from the definition: the ray's parameter range inside each pair of
/// planes, intersected; a ray parallel to a pair is inside or outside it everywhere.
bool slabs(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi, double& t0, double& t1) {
    t0 = 0;
    t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return false;
            continue;
        }
        const double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    return t0 <= t1;
}

TEST(Interpolant, RaysAreClippedToTheBoxMOfTheActiveVoxels) {
    const auto grid = randomField();
    for (Interpolation interp : {Interpolation::Trilinear, Interpolation::Nearest}) {
        const LoadedVolume v = test::loadThroughFile(grid, "interp-clip.vdb", interp);
        const MediumGeometry& g = v.medium->geometry();
        // model.md §1: M = [a − 1, b + 1] (trilinear) or [a − ½, b + ½] (nearest).
        const openvdb::CoordBBox bb = grid->evalActiveVoxelBoundingBox();
        const double pad = interp == Interpolation::Nearest ? 0.5 : 1.0;
        const Vec3 lo(bb.min().x() - pad, bb.min().y() - pad, bb.min().z() - pad);
        const Vec3 hi(bb.max().x() + pad, bb.max().y() + pad, bb.max().z() + pad);
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(g.boxLo[a], lo[a]);
            EXPECT_EQ(g.boxHi[a], hi[a]);
        }
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> pos(-20, 30), dir(-1, 1);
        int hits = 0;
        for (int n = 0; n < 20000; ++n) {
            Vec3 o(pos(rng), pos(rng), pos(rng)), d(dir(rng), dir(rng), dir(rng));
            if (n % 10 == 0) d[n / 10 % 3] = 0;  // parallel to a pair of faces
            if (n % 7 == 0) o = (lo + hi) * 0.5;  // starting inside
            double r0, r1, t0 = 0, t1 = std::numeric_limits<double>::infinity();
            const bool expected = slabs(o, d, lo, hi, r0, r1);
            const bool got = clipToBox(Ray{o, d}, g.boxLo, g.boxHi, t0, t1);
            ASSERT_EQ(got, expected) << n;
            if (!got) continue;
            ++hits;
            EXPECT_NEAR(t0, r0, 1e-12 * (1 + std::abs(r0))) << n;
            EXPECT_NEAR(t1, r1, 1e-12 * (1 + std::abs(r1))) << n;
        }
        EXPECT_GT(hits, 2000);
    }
}

}  // namespace
}  // namespace vdbmarch
