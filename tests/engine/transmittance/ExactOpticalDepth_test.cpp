// The `exact` shadow estimator (model.md §6): per-cell 2-point Gauss–Legendre equals a
// brute-force quadrature of the same interpolant, for any ray and either traversal, and
// unlike the jittered `lattice` sum it has no Jensen bias on small media.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/openvdb/Densify.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/transmittance/ExactOpticalDepth.h"
#include "vdbmarch/engine/MarchParams.h"
#include "vdbmarch/engine/transmittance/ShadowTracer.h"
#include "support/LoadedFields.h"

namespace vdbmarch {
namespace {

/// A 6³ field of random values in [0, 1] (a quarter of them 0), so cells mix zero and
/// non-zero corners and the interpolant has kinks at every cell plane.
openvdb::FloatGrid::Ptr randomField(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> value(0.0f, 1.0f);
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    auto acc = grid->getAccessor();
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            for (int k = 0; k < 6; ++k) {
                const float v = value(rng);
                if (v > 0.25f) acc.setValue(openvdb::Coord(i + 5, j - 3, k + 6), v);  // crosses a leaf border
            }
    return grid;
}

struct Media {
    LoadedVolume sparse;
    std::unique_ptr<DenseField> dense;
};

const Media& media(Interpolation interp) {
    static Media m[2];
    Media& out = m[interp == Interpolation::Nearest];
    if (!out.sparse.medium) {
        out.sparse = test::loadThroughFile(randomField(7), interp == Interpolation::Nearest ? "exact-n.vdb" : "exact-t.vdb",
                                           interp);
        out.dense = densify(test::sparseOf(out.sparse));
    }
    return out;
}

/// Midpoint rule with n intervals over [s0, s1] of the product's own interpolant: the
/// reference the closed form must match (its error ~ L·h²·f''/24 ≈ 1e-10 relative here).
double bruteForce(DenseField::Sampler& s, const Ray& ray, double s0, double s1, int n = 200000) {
    double sum = 0;
    const double h = (s1 - s0) / n;
    for (int i = 0; i < n; ++i) sum += s.density(ray.at(s0 + (i + 0.5) * h));
    return sum * h;
}

template <class MediumT>
double exactOf(const MediumT& medium, const Ray& ray, double s0, double s1) {
    SpanList spans;
    medium.spans(ray, s0, s1, spans);
    auto sampler = medium.sampler();
    ExactDepthQuery q;
    q.s0 = s0;
    q.s1 = s1;
    q.pad = 1e-9;
    q.nearest = medium.geometry().interpolation == Interpolation::Nearest;
    std::uint64_t cells = 0;
    return exactOpticalDepth(sampler, ray, spans, q, cells);
}

struct RayCase {
    Vec3 o, d;
    const char* what;
};

std::vector<RayCase> rayCases(unsigned seed) {
    // Index box of the field: [5, 10] × [-3, 2] × [6, 11]; M = [4, 11] × [-4, 3] × [5, 12].
    std::vector<RayCase> rays = {
        {{7, -1, 0}, {0.2, 0.1, 1}, "oblique, from outside"},
        {{7, 0, 0}, {0.3, 0, 1}, "in the cell face y = 0"},
        {{8, 0, 0}, {0, 0, 1}, "along the cell edge x = 8, y = 0"},
        {{4, -4, 5}, {1, 1, 1}, "through lattice corners"},
        {{6.3, -1.7, 8.1}, {-0.4, 0.9, 0.2}, "starting inside a cell"},
        {{7.5, -0.5, 8.5}, {0, 1, 0}, "axis-parallel from inside"},
        {{11, 3, 12}, {-1, -1, -1}, "through corners, reversed"},
    };
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(3.0, 13.0), dir(-1.0, 1.0);
    for (int i = 0; i < 120; ++i) {
        Vec3 d(dir(rng), dir(rng), dir(rng));
        if (i % 10 == 0) d[i % 3] = 0;  // some in axis planes
        rays.push_back({Vec3(pos(rng), pos(rng) - 8, pos(rng)), normalize(d), "random"});
    }
    return rays;
}

void checkAgainstBruteForce(Interpolation interp) {
    const Media& m = media(interp);
    const MediumGeometry& g = m.sparse.medium->geometry();
    auto sampler = m.dense->sampler();
    int checked = 0;
    double worst = 0;
    for (const RayCase& rc : rayCases(11)) {
        for (const bool reversed : {false, true}) {
            Ray ray{rc.o, rc.d};
            double s0 = 0, s1 = std::numeric_limits<double>::infinity();
            if (!clipToBox(ray, g.boxLo, g.boxHi, s0, s1)) continue;
            if (reversed) {  // the same chord walked the other way
                ray = Ray{ray.at(s1), rc.d * -1.0};
                s1 -= s0;
                s0 = 0;
            }
            const double ref = bruteForce(sampler, ray, s0, s1);
            const double sparse = exactOf(test::sparseOf(m.sparse), ray, s0, s1), dense = exactOf(*m.dense, ray, s0, s1);
            EXPECT_EQ(sparse, dense) << rc.what << ": HDDA and dense DDA must give the same bits";
                    // Measured worst: 1.2e-10 (trilinear), 1.1e-5 (nearest, see below).
            const double tol = interp == Interpolation::Nearest ? 3e-5 : 1e-7;
            EXPECT_NEAR(sparse, ref, tol * std::max(ref, 1e-3)) << rc.what << (reversed ? " (reversed)" : "");
            if (ref > 1e-3) worst = std::max(worst, std::abs(sparse - ref) / ref);
            ++checked;
        }
    }
    std::printf("exact optical depth vs brute force (%s): %d rays, worst relative error %.2e\n",
                interp == Interpolation::Nearest ? "nearest" : "trilinear", checked, worst);
    EXPECT_GT(checked, 100);
}

TEST(ExactOpticalDepth, EqualsBruteForceQuadratureTrilinear) { checkAgainstBruteForce(Interpolation::Trilinear); }

// Nearest: the field is piecewise constant, so the midpoint rule's error is one interval's
// worth per jump (h ≈ 5e-5 voxel against chords of a few voxels): 3e-5 relative.
TEST(ExactOpticalDepth, EqualsBruteForceQuadratureNearest) { checkAgainstBruteForce(Interpolation::Nearest); }

TEST(ExactOpticalDepth, ZeroWhereTheRayMissesAndStopsPastTheThreshold) {
    const Media& m = media(Interpolation::Trilinear);
    const MediumGeometry& g = m.sparse.medium->geometry();
    Ray ray{Vec3(7.2, -0.4, 0), Vec3(0, 0, 1)};
    double s0 = 0, s1 = std::numeric_limits<double>::infinity();
    ASSERT_TRUE(clipToBox(ray, g.boxLo, g.boxHi, s0, s1));
    const double full = exactOf(test::sparseOf(m.sparse), ray, s0, s1);
    ASSERT_GT(full, 0.5);
    SpanList spans;
    test::sparseOf(m.sparse).spans(ray, s0, s1, spans);
    auto sampler = test::sparseOf(m.sparse).sampler();
    ExactDepthQuery q;
    q.s0 = s0;
    q.s1 = s1;
    q.stop = 0.25 * full;
    std::uint64_t cells = 0;
    const double stopped = exactOpticalDepth(sampler, ray, spans, q, cells);
    EXPECT_GT(stopped, q.stop);  // the value where it stopped is kept (model.md §6)
    EXPECT_LT(stopped, full);
    spans.clear();
    EXPECT_EQ(exactOpticalDepth(sampler, ray, spans, q, cells), 0.0);
}

/// [0, 31]³ of 0.5 voxel by voxel: 26 of its bricks uniform (UniformBrick.h), those at
/// its upper faces not (their lattice reaches the zero plane 32).
struct Block {
    LoadedVolume sparse;
    std::unique_ptr<DenseField> dense;
};
const Block& block() {
    static const Block b = [] {
        Block out;
        out.sparse = test::loadThroughFile(test::makeBox(openvdb::Coord(0), openvdb::Coord(31), 0.5f), "exact-block.vdb");
        out.dense = densify(test::sparseOf(out.sparse));
        return out;
    }();
    return b;
}

/// A sampler that names no brick uniform: the cell-by-cell walk, for comparison.
template <class SamplerT>
struct CellByCell {
    SamplerT s;
    void corners(int i, int j, int k, float v[8]) { s.corners(i, j, k, v); }
    float voxel(int i, int j, int k) { return s.voxel(i, j, k); }
    float uniformDensity(int, int, int) const { return 0.0f; }
};

template <class SamplerT>
double exactWith(SamplerT& sampler, const Ray& ray, const SpanList& spans, double s0, double s1, std::uint64_t& cells,
                 double stop = std::numeric_limits<double>::infinity()) {
    ExactDepthQuery q;
    q.s0 = s0;
    q.s1 = s1;
    q.pad = 1e-9;
    q.stop = stop;
    return exactOpticalDepth(sampler, ray, spans, q, cells);
}

/// One ray through the block, clipped to its box: the depth through the pool's sampler
/// (HDDA spans), the dense copy (DDA spans) and cell by cell, and the cells each read.
struct BlockDepths {
    bool hit = false;
    double s0 = 0, s1 = 0, sparse = 0, dense = 0, cellwise = 0;
    std::uint64_t cells = 0, denseCells = 0, cellwiseCells = 0;
};
BlockDepths blockDepths(const Ray& ray, double stop = std::numeric_limits<double>::infinity()) {
    const Block& b = block();
    const SparseField& sparse = test::sparseOf(b.sparse);
    BlockDepths out;
    out.s1 = std::numeric_limits<double>::infinity();
    out.hit = clipToBox(ray, sparse.geometry().boxLo, sparse.geometry().boxHi, out.s0, out.s1);
    if (!out.hit) return out;
    SpanList spans, denseSpans;
    sparse.coarseSpans(ray, out.s0, out.s1, spans);
    b.dense->coarseSpans(ray, out.s0, out.s1, denseSpans);
    auto sampler = sparse.sampler();
    auto denseSampler = b.dense->sampler();
    CellByCell<SparseField::Sampler> cellwise{sparse.sampler()};
    out.sparse = exactWith(sampler, ray, spans, out.s0, out.s1, out.cells, stop);
    out.dense = exactWith(denseSampler, ray, denseSpans, out.s0, out.s1, out.denseCells, stop);
    out.cellwise = exactWith(cellwise, ray, spans, out.s0, out.s1, out.cellwiseCells, stop);
    return out;
}

TEST(ExactOpticalDepth, CrossesAUniformBrickAsOneChord) {
    // Along x through the block's inside: 0.5 over [0, 31] and the two ramps to 0 over
    // one voxel each, ∫ = 15.5 + 2·0.25 = 16 in closed form.
    const Ray ray{Vec3(-5, 12.5, 12.5), Vec3(1, 0, 0)};
    const BlockDepths d = blockDepths(ray);
    ASSERT_TRUE(d.hit);
    EXPECT_NEAR(d.sparse, 16.0, 1e-12);
    EXPECT_EQ(d.sparse, d.dense) << "HDDA and dense DDA";
    EXPECT_NEAR(d.cellwise, d.sparse, 1e-12);
    // Cell −1, the bricks at 0, 8 and 16 whole, then the eight cells 24 … 31.
    EXPECT_EQ(d.cells, 12u);
    EXPECT_EQ(d.denseCells, 12u);
    EXPECT_EQ(d.cellwiseCells, 33u);
    // A stop inside a uniform brick: walked cell by cell there, so it stops where it always
    // did, at the first cell past the threshold (0.25 + 6 · 0.5).
    const BlockDepths stopped = blockDepths(ray, 3.0);
    EXPECT_NEAR(stopped.sparse, 3.25, 1e-12);
    EXPECT_NEAR(stopped.dense, 3.25, 1e-12);
    EXPECT_EQ(stopped.cellwise, stopped.sparse);
}

TEST(ExactOpticalDepth, UniformBricksKeepTheIntegralOnAnyRay) {
    // Rays in every direction, from outside and from inside the block (shadow rays start
    // at camera samples), through edges and corners: the integral against the midpoint
    // rule of the same interpolant, the same bits from both traversals, and within
    // rounding of the cell-by-cell walk, which reads more cells.
    auto ref = block().dense->sampler();
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> pos(-3.0, 35.0), dir(-1.0, 1.0);
    std::vector<Ray> rays = {{Vec3(0, 0, 0), normalize(Vec3(1, 1, 1))},   // along the brick corners' diagonal
                             {Vec3(8, 8, -2), Vec3(0, 0, 1)},              // along a brick edge
                             {Vec3(16, 3.5, 4.5), normalize(Vec3(1, 1, 0))}};  // through brick edges
    for (int i = 0; i < 200; ++i) {
        Vec3 d(dir(rng), dir(rng), dir(rng));
        if (i % 10 == 0) d[i % 3] = 0;
        rays.push_back({Vec3(pos(rng), pos(rng), pos(rng)), normalize(d)});
    }
    std::uint64_t cells = 0, cellwiseCells = 0;
    double worst = 0;
    int checked = 0;
    for (const Ray& ray : rays) {
        const BlockDepths d = blockDepths(ray);
        if (!d.hit) continue;
        cells += d.cells;
        cellwiseCells += d.cellwiseCells;
        EXPECT_EQ(d.sparse, d.dense);
        EXPECT_NEAR(d.sparse, d.cellwise, 1e-12 * std::max(1.0, d.cellwise));
        const double brute = bruteForce(ref, ray, d.s0, d.s1, 400000);
        EXPECT_NEAR(d.sparse, brute, 1e-7 * std::max(brute, 1e-3));
        if (brute > 1e-3) worst = std::max(worst, std::abs(d.sparse - brute) / brute);
        ++checked;
    }
    std::printf("uniform bricks: %d rays, %llu cells read (%llu cell by cell), worst relative error %.2e\n", checked,
                static_cast<unsigned long long>(cells), static_cast<unsigned long long>(cellwiseCells), worst);
    // Measured: 144 rays, 2399 cells against 3638 (26 of the block's 64 bricks are uniform).
    EXPECT_GT(checked, 120);
    EXPECT_LT(cells * 4, cellwiseCells * 3);
}

/// A Gaussian blob about 6 voxels across (σ = 1.3 voxels, cut at 3σ), peak 0.8.
const LoadedVolume& smallBlob() {
    static const LoadedVolume v = [] {
        auto grid = test::sampleFunction(openvdb::math::Transform::createLinearTransform(1.0), openvdb::Vec3d(-4),
                                         openvdb::Vec3d(4), [](const openvdb::Vec3d& p) {
                                             const double r2 = p.lengthSqr();
                                             return r2 > 16 ? 0.0f : float(0.8 * std::exp(-r2 / (2 * 1.3 * 1.3)));
                                         });
        return test::loadThroughFile(grid, "small-gauss.vdb");
    }();
    return v;
}

TEST(ExactOpticalDepth, NoJensenBiasWhereTheLatticeSumHasIt) {
    const SparseField& medium = test::sparseOf(smallBlob());
    RenderSettings scene;
    scene.render.min_transmittance = 0;
    MarchParams exactP = MarchParams::fromSettings(scene, medium.geometry());
    scene.render.shadow_estimator = ShadowEstimator::Lattice;
    MarchParams latticeP = MarchParams::fromSettings(scene, medium.geometry());
    ShadowTracer<SparseField, ShadowEstimator::Exact> exact(medium, exactP);
    ShadowTracer<SparseField, ShadowEstimator::Lattice> lattice(medium, latticeP);
    auto dense = densify(medium);
    auto ref = dense->sampler();
    const MediumGeometry& g = medium.geometry();
    const DirectionalLight& light = exactP.lights.directional[0];
    // Density-weighted mean of T_l over points of the blob, as an image would weigh them;
    // the lattice estimate averaged over 64 stratified offsets at shadow_step 1.
    double wTrue = 0, wExact = 0, wLattice = 0;
    constexpr int kOffsets = 64;
    for (double x = -3; x <= 3; x += 0.37)
        for (double y = -3; y <= 3; y += 0.41)
            for (double z = -3; z <= 3; z += 0.43) {
                const Vec3 p(x, y, z);
                const double w = ref.density(p);
                if (!(w > 0)) continue;
                Ray ray{p, light.dirIndex};
                double s0 = 0, s1 = std::numeric_limits<double>::infinity();
                ASSERT_TRUE(clipToBox(ray, g.boxLo, g.boxHi, s0, s1));
                wTrue += w * std::exp(-bruteForce(ref, ray, s0, s1, 20000));
                wExact += w * std::exp(-exact.depth(p, light, 0.0));
                double t = 0;
                for (int k = 0; k < kOffsets; ++k) t += std::exp(-lattice.depth(p, light, (k + 0.5) / kOffsets));
                wLattice += w * t / kOffsets;
            }
    const double biasExact = wExact / wTrue - 1, biasLattice = wLattice / wTrue - 1;
    std::printf("6-voxel Gaussian, mean T_l bias: exact %.2e, lattice (shadow_step 1, jitter-averaged) %.2e\n",
                biasExact, biasLattice);
    // Measured: lattice +3.2e-3, exact 3e-11. The lattice is bounded from both sides: its
    // Jensen gap is about ½·Var(h_s Σ d)·T_l, a few tenths of a percent on a 6-voxel blob
    // at shadow_step 1; a lattice that lost its jitter or summed twice leaves the window.
    EXPECT_GT(biasLattice, 2e-3);          // the lattice sum inside exp() overestimates T_l...
    EXPECT_LT(biasLattice, 4.5e-3);        // ...by a Jensen gap, not more
    EXPECT_LT(std::abs(biasExact), 1e-4);  // ...the exact estimator does not
}

}  // namespace
}  // namespace vdbmarch
