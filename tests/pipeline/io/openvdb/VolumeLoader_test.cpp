/// @file VolumeLoader_test.cpp
/// loadVolume on small VDB files written with OpenVDB: sanitising (model.md §1), the
/// support box M, world placement, and the grid choice and refusals of scene.md.
/// Densities are compared exactly (EXPECT_EQ / EXPECT_DOUBLE_EQ) where every input is a
/// float and the trilinear weights are dyadic (0, 0.25, 0.5, ...), so the arithmetic is
/// exact; elsewhere the tolerance is stated beside the check.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <openvdb/math/Maps.h>
#include <openvdb/math/Transform.h>
#include "vdbmarch/core/openvdb/Grids.h"
#include <openvdb/tools/LevelSetSphere.h>

#include "support/TestVolumes.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"
#include "support/LoadedFields.h"

namespace {

using namespace vdbmarch;
using openvdb::Coord;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

/// The message of the Input error `f` throws, or a marker that makes the caller fail.
template <class F>
std::string inputError(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        if (e.kind() != ErrorKind::Input) return std::string("<not an Input error: ") + e.what() + ">";
        const std::string m = e.what();
        if (m.find('\n') != std::string::npos) return "<multi-line message: " + m + ">";
        return m;
    } catch (const std::exception& e) {
        return std::string("<not a vdbmarch::Error: ") + e.what() + ">";
    }
    return "<no error>";
}

bool contains(const std::string& s, const std::string& needle) { return s.find(needle) != std::string::npos; }

double densityAt(const LoadedVolume& v, double x, double y, double z) {
    auto s = test::sparseOf(v).sampler();
    return s.density(Vec3(x, y, z));
}

openvdb::FloatGrid::Ptr emptyFloat(const std::string& name, float background = 0.0f) {
    openvdb::initialize();
    auto g = openvdb::FloatGrid::create(background);
    g->setName(name);
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    return g;
}

// ---------------------------------------------------------------------------------------
// Sanitising: NaN/Inf, negatives, inactive values, background, tiles, double precision.
// ---------------------------------------------------------------------------------------

TEST(VolumeLoader, NonFiniteVoxelsReadAsZeroAndAreCounted) {
    auto g = emptyFloat("density");
    auto acc = g->getAccessor();
    acc.setValueOn(Coord(0, 0, 0), kNaN);
    acc.setValueOn(Coord(1, 0, 0), kInf);
    acc.setValueOn(Coord(2, 0, 0), -kInf);  // -Inf is non-finite first, not "negative"
    acc.setValueOn(Coord(3, 0, 0), 1.0f);
    acc.setValueOn(Coord(4, 0, 0), 2.0f);
    const LoadedVolume v = test::loadThroughFile(g, "nonfinite.vdb");

    EXPECT_EQ(v.report.nonFinite, 3u);
    EXPECT_EQ(v.report.negative, 0u);
    ASSERT_EQ(v.report.warnings.size(), 1u);
    EXPECT_TRUE(contains(v.report.warnings[0], "NaN")) << v.report.warnings[0];
    EXPECT_TRUE(contains(v.report.warnings[0], "3")) << v.report.warnings[0];

    EXPECT_EQ(densityAt(v, 0, 0, 0), 0.0);
    EXPECT_EQ(densityAt(v, 1, 0, 0), 0.0);
    EXPECT_EQ(densityAt(v, 2, 0, 0), 0.0);
    // Sanitised *before* interpolation: a blend with a NaN/Inf corner would be NaN/Inf.
    EXPECT_EQ(densityAt(v, 0.5, 0.25, 0), 0.0);
    EXPECT_EQ(densityAt(v, 2.5, 0, 0), 0.5);  // 0 and 1 blended half-half
    EXPECT_EQ(densityAt(v, 3.5, 0, 0), 1.5);
    EXPECT_EQ(densityAt(v, 4, 0, 0), 2.0);
}

TEST(VolumeLoader, NegativeVoxelsReadAsZeroAndAreCounted) {
    auto g = emptyFloat("density");
    auto acc = g->getAccessor();
    acc.setValueOn(Coord(0, 0, 0), -0.5f);
    acc.setValueOn(Coord(1, 0, 0), 1.0f);
    acc.setValueOn(Coord(2, 0, 0), -3.0f);
    const LoadedVolume v = test::loadThroughFile(g, "negative.vdb");

    EXPECT_EQ(v.report.negative, 2u);
    EXPECT_EQ(v.report.nonFinite, 0u);
    EXPECT_EQ(densityAt(v, 0, 0, 0), 0.0);
    EXPECT_EQ(densityAt(v, 2, 0, 0), 0.0);
    // Clamped before interpolation: unclamped, (−0.5 + 1) / 2 would give 0.25.
    EXPECT_EQ(densityAt(v, 0.5, 0, 0), 0.5);
    EXPECT_EQ(densityAt(v, 1.5, 0, 0), 0.5);
    EXPECT_EQ(densityAt(v, 1, 0, 0), 1.0);
}

TEST(VolumeLoader, InactiveVoxelsReadAsZeroWhateverTheyStore) {
    auto g = emptyFloat("density");
    auto acc = g->getAccessor();
    acc.setValueOn(Coord(0, 0, 0), 1.0f);
    acc.setValueOff(Coord(1, 0, 0), 5.0f);
    acc.setValueOff(Coord(-1, 0, 0), kNaN);
    acc.setValueOff(Coord(0, 1, 0), -7.0f);
    const std::string path = test::writeVdb("inactive.vdb", {g});

    // The fixture must really store the inactive values, or this test proves nothing.
    {
        openvdb::io::File f(path);
        f.open();
        auto back = openvdb::gridPtrCast<openvdb::FloatGrid>(f.readGrid("density"));
        ASSERT_TRUE(back);
        ASSERT_EQ(back->tree().getValue(Coord(1, 0, 0)), 5.0f);
        ASSERT_FALSE(back->tree().isValueOn(Coord(1, 0, 0)));
        ASSERT_TRUE(std::isnan(back->tree().getValue(Coord(-1, 0, 0))));
    }

    const LoadedVolume v = loadVolume(path, "", Interpolation::Trilinear);
    EXPECT_EQ(densityAt(v, 1, 0, 0), 0.0);
    EXPECT_EQ(densityAt(v, -1, 0, 0), 0.0);
    EXPECT_EQ(densityAt(v, 0, 1, 0), 0.0);
    EXPECT_EQ(densityAt(v, 0.5, 0, 0), 0.5);   // 1 blended with an inactive 5 → 0.5, not 3
    EXPECT_EQ(densityAt(v, -0.5, 0, 0), 0.5);  // not NaN
    EXPECT_EQ(densityAt(v, 0, 0.5, 0), 0.5);   // not -3
    EXPECT_EQ(v.report.negative, 0u);          // only active values are counted
    EXPECT_EQ(v.report.nonFinite, 0u);
    EXPECT_EQ(v.medium->geometry().activeVoxels, 1u);

    const LoadedVolume n = loadVolume(path, "", Interpolation::Nearest);
    EXPECT_EQ(densityAt(n, 1, 0, 0), 0.0);
    EXPECT_EQ(densityAt(n, 0.4, 0, 0), 1.0);
}

TEST(VolumeLoader, NonZeroBackgroundIsIgnoredWithAWarning) {
    auto g = emptyFloat("density", 2.0f);
    auto acc = g->getAccessor();
    for (int x = 0; x <= 3; ++x)
        for (int y = 0; y <= 3; ++y)
            for (int z = 0; z <= 3; ++z) acc.setValueOn(Coord(x, y, z), 1.0f);
    const LoadedVolume v = test::loadThroughFile(g, "background.vdb");

    EXPECT_EQ(v.report.background, 2.0);
    ASSERT_EQ(v.report.warnings.size(), 1u);
    EXPECT_TRUE(contains(v.report.warnings[0], "background")) << v.report.warnings[0];
    EXPECT_TRUE(contains(v.report.warnings[0], "2")) << v.report.warnings[0];
    EXPECT_EQ(densityAt(v, 1.5, 1.5, 1.5), 1.0);
    EXPECT_EQ(densityAt(v, -0.5, 1, 1), 0.5);  // the outside corner reads 0, not 2 (would be 1.5)
    EXPECT_EQ(densityAt(v, -1, 1, 1), 0.0);
    EXPECT_EQ(densityAt(v, 50, 50, 50), 0.0);   // far away, in an empty root slot
    EXPECT_EQ(densityAt(v, 4, 1, 1), 0.0);      // same leaf, inactive voxel holding 2

    // A zero background gives no warning at all.
    const LoadedVolume quiet = test::loadThroughFile(test::makeBox(Coord(0), Coord(3), 1.0f), "quiet.vdb");
    EXPECT_TRUE(quiet.report.warnings.empty());
    EXPECT_EQ(quiet.report.background, 0.0);
}

TEST(VolumeLoader, ActiveTilesReadAsTheirValueInactiveTilesAsZero) {
    auto g = emptyFloat("density");
    // Level 1 = a tile of the lowest internal node: an 8^3 block with no leaf.
    g->tree().addTile(1, Coord(64, 0, 0), 3.0f, /*active=*/true);
    g->tree().addTile(1, Coord(128, 0, 0), 9.0f, /*active=*/false);
    g->tree().addTile(1, Coord(192, 0, 0), -2.0f, /*active=*/true);
    g->tree().setValueOn(Coord(0, 0, 0), 1.0f);
    ASSERT_EQ(g->tree().activeTileCount(), 2u);
    const LoadedVolume v = test::loadThroughFile(g, "tiles.vdb");

    EXPECT_EQ(densityAt(v, 66.5, 3.5, 3.5), 3.0);
    EXPECT_EQ(densityAt(v, 64, 0, 0), 3.0);
    EXPECT_EQ(densityAt(v, 71.5, 3, 3), 1.5);  // the tile's last voxel blended with outside 0
    EXPECT_EQ(densityAt(v, 63.5, 3, 3), 1.5);
    EXPECT_EQ(densityAt(v, 131, 3, 3), 0.0);   // inactive tile holding 9
    EXPECT_EQ(densityAt(v, 195, 3, 3), 0.0);   // active tile holding -2
    EXPECT_GE(v.report.negative, 1u);          // the negative tile was noticed
    EXPECT_EQ(densityAt(v, 0, 0, 0), 1.0);

    const MediumGeometry& m = v.medium->geometry();
    // [a, b] spans the voxel and both active tiles (the inactive one does not count).
    EXPECT_EQ(m.activeLo, (std::array<int, 3>{0, 0, 0}));
    EXPECT_EQ(m.activeHi, (std::array<int, 3>{199, 7, 7}));
    EXPECT_EQ(m.activeVoxels, 1u + 512u + 512u);
}

TEST(VolumeLoader, NonFiniteTileReadsAsZero) {
    auto g = emptyFloat("density");
    g->tree().addTile(1, Coord(0, 0, 0), kNaN, true);
    g->tree().setValueOn(Coord(100, 0, 0), 1.0f);
    const LoadedVolume v = test::loadThroughFile(g, "nantile.vdb");
    EXPECT_EQ(densityAt(v, 3.5, 3.5, 3.5), 0.0);
    EXPECT_GE(v.report.nonFinite, 1u);
    EXPECT_FALSE(v.report.warnings.empty());
}

TEST(VolumeLoader, DoubleGridLoadsTheSameDensitiesAsFloat) {
    openvdb::initialize();
    auto f = emptyFloat("density");
    auto d = openvdb::DoubleGrid::create(0.0);
    d->setName("density");
    d->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto fa = f->getAccessor();
    auto da = d->getAccessor();
    for (int x = -3; x <= 5; ++x)
        for (int y = 0; y <= 4; ++y)
            for (int z = 0; z <= 9; ++z) {
                const double value = 0.1 * (x + 3) + 0.37 * y + 0.011 * z * z;  // not dyadic on purpose
                fa.setValueOn(Coord(x, y, z), static_cast<float>(value));
                da.setValueOn(Coord(x, y, z), value);
            }
    da.setValueOn(Coord(6, 0, 0), std::numeric_limits<double>::quiet_NaN());
    fa.setValueOn(Coord(6, 0, 0), kNaN);
    da.setValueOn(Coord(7, 0, 0), -1.0);
    fa.setValueOn(Coord(7, 0, 0), -1.0f);
    const auto xf = openvdb::math::Transform::createLinearTransform(0.25);
    f->setTransform(xf);
    d->setTransform(xf->copy());

    const LoadedVolume lf = loadVolume(test::writeVdb("float.vdb", {f}), "", Interpolation::Trilinear);
    const LoadedVolume ld = loadVolume(test::writeVdb("double.vdb", {d}), "", Interpolation::Trilinear);
    EXPECT_EQ(ld.report.grid.valueType, "double");
    EXPECT_EQ(lf.report.grid.valueType, "float");
    EXPECT_EQ(ld.report.nonFinite, 1u);
    EXPECT_EQ(ld.report.negative, 1u);
    EXPECT_EQ(ld.medium->geometry().activeLo, lf.medium->geometry().activeLo);
    EXPECT_EQ(ld.medium->geometry().activeHi, lf.medium->geometry().activeHi);
    EXPECT_EQ(ld.medium->geometry().voxelSize, 0.25);
    // Both are rounded to float once, the same way: bit-identical densities.
    auto sf = test::sparseOf(lf).sampler();
    auto sd = test::sparseOf(ld).sampler();
    int nonZero = 0;
    for (double x = -4.2; x < 8; x += 0.77)
        for (double y = -0.9; y < 5; y += 0.61)
            for (double z = -1.1; z < 11; z += 1.3) {
                const double a = sf.density(Vec3(x, y, z)), b = sd.density(Vec3(x, y, z));
                ASSERT_EQ(a, b) << x << "," << y << "," << z;
                nonZero += a > 0;
            }
    EXPECT_GT(nonZero, 100);  // the comparison covered the volume, not only empty space
}

TEST(VolumeLoader, HalfStoredFloatsLoad) {
    auto g = test::makeBox(Coord(0), Coord(4), 0.7f);
    g->setSaveFloatAsHalf(true);
    const LoadedVolume v = test::loadThroughFile(g, "half.vdb");
    EXPECT_TRUE(v.report.grid.halfStored);
    EXPECT_NEAR(densityAt(v, 2, 2, 2), 0.7, 1e-3);  // half has an 11-bit significand: 0.7 ± 2.5e-4
}

// ---------------------------------------------------------------------------------------
// Geometry: M, voxel size, world placement.
// ---------------------------------------------------------------------------------------

TEST(VolumeLoader, SupportBoxIsActiveBoxPaddedByOneOrByAHalf) {
    auto g = test::makeBox(Coord(2, -3, 7), Coord(5, 4, 7), 1.0f);
    const std::string path = test::writeVdb("support.vdb", {g});

    const LoadedVolume t = loadVolume(path, "", Interpolation::Trilinear);
    const MediumGeometry& m = t.medium->geometry();
    EXPECT_EQ(m.activeLo, (std::array<int, 3>{2, -3, 7}));
    EXPECT_EQ(m.activeHi, (std::array<int, 3>{5, 4, 7}));
    EXPECT_EQ(m.activeVoxels, 4u * 8u * 1u);
    EXPECT_EQ(m.interpolation, Interpolation::Trilinear);
    EXPECT_EQ(m.boxLo, Vec3(1, -4, 6));
    EXPECT_EQ(m.boxHi, Vec3(6, 5, 8));
    // d > 0 just inside M, 0 on its boundary: M is exactly the trilinear support.
    EXPECT_GT(densityAt(t, 1.001, 0, 7), 0.0);
    EXPECT_EQ(densityAt(t, 1.0, 0, 7), 0.0);
    EXPECT_GT(densityAt(t, 3, 0, 7.999), 0.0);
    EXPECT_EQ(densityAt(t, 3, 0, 8.0), 0.0);

    const LoadedVolume n = loadVolume(path, "", Interpolation::Nearest);
    const MediumGeometry& mn = n.medium->geometry();
    EXPECT_EQ(mn.interpolation, Interpolation::Nearest);
    EXPECT_EQ(mn.boxLo, Vec3(1.5, -3.5, 6.5));
    EXPECT_EQ(mn.boxHi, Vec3(5.5, 4.5, 7.5));
    // Voxel i fills [i − ½, i + ½): a step function, not a blend.
    EXPECT_EQ(densityAt(n, 1.5, 0, 7), 1.0);
    EXPECT_EQ(densityAt(n, 1.49, 0, 7), 0.0);
    EXPECT_EQ(densityAt(n, 5.49, 0, 7.49), 1.0);
    EXPECT_EQ(densityAt(n, 3, 0, 7.5), 0.0);
}

TEST(VolumeLoader, VoxelSizeIsTheSmallestColumnOfANonUniformMap) {
    // A = R_z(30°) · diag(0.5, 2, 3), plus an offset. Columns of A have lengths 0.5, 2, 3;
    // its rows have lengths ≈ 1.090, 1.750, 3, so a row-based size (1.09) would fail.
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
    // OpenVDB multiplies row vectors: row i of the matrix is the image of e_i.
    const openvdb::Mat4d m(0.5 * c, 0.5 * s, 0.0, 0.0,  //
                           -2.0 * s, 2.0 * c, 0.0, 0.0,  //
                           0.0, 0.0, 3.0, 0.0,           //
                           10.0, -20.0, 30.0, 1.0);
    auto g = test::makeBox(Coord(0), Coord(3), 1.0f);
    g->setTransform(openvdb::math::Transform::createLinearTransform(m));
    const openvdb::Vec3d vs = g->voxelSize();
    ASSERT_NEAR(vs.x(), 0.5, 1e-12);  // the fixture is what the comment says
    ASSERT_NEAR(vs.y(), 2.0, 1e-12);
    ASSERT_NEAR(vs.z(), 3.0, 1e-12);
    const LoadedVolume v = test::loadThroughFile(g, "nonuniform.vdb");
    const MediumGeometry& geo = v.medium->geometry();
    EXPECT_NEAR(geo.voxelSize, 0.5, 1e-12);

    // World placement is the grid's own map (same convention as OpenVDB's indexToWorld).
    for (const openvdb::Vec3d p : {openvdb::Vec3d(0, 0, 0), openvdb::Vec3d(1, 0, 0), openvdb::Vec3d(0, 1, 0),
                                   openvdb::Vec3d(-2.5, 3.25, 7), openvdb::Vec3d(4, 4, -1)}) {
        const openvdb::Vec3d w = g->indexToWorld(p);
        const Vec3 got = geo.indexToWorld.apply(Vec3(p.x(), p.y(), p.z()));
        EXPECT_NEAR(got.x, w.x(), 1e-12);
        EXPECT_NEAR(got.y, w.y(), 1e-12);
        EXPECT_NEAR(got.z, w.z(), 1e-12);
        const Vec3 back = geo.worldToIndex.apply(got);
        EXPECT_NEAR(back.x, p.x(), 1e-12);
        EXPECT_NEAR(back.y, p.y(), 1e-12);
        EXPECT_NEAR(back.z, p.z(), 1e-12);
    }
}

TEST(VolumeLoader, MirroredAndShearedMapsKeepColumnLengths) {
    // Mirror in x with |scale| 0.25; shear y into x. Columns: (-0.25, 0, 0), (0.5, 1, 0), (0, 0, 1).
    const openvdb::Mat4d m(-0.25, 0.0, 0.0, 0.0,  //
                           0.5, 1.0, 0.0, 0.0,    //
                           0.0, 0.0, 1.0, 0.0,    //
                           0.0, 0.0, 0.0, 1.0);
    auto g = test::makeBox(Coord(0), Coord(2), 1.0f);
    g->setTransform(openvdb::math::Transform::createLinearTransform(m));
    const LoadedVolume v = test::loadThroughFile(g, "mirror.vdb");
    EXPECT_NEAR(v.medium->geometry().voxelSize, 0.25, 1e-12);
    const Vec3 w = v.medium->geometry().indexToWorld.apply(Vec3(1, 2, 3));
    const openvdb::Vec3d ref = g->indexToWorld(openvdb::Vec3d(1, 2, 3));
    EXPECT_NEAR(w.x, ref.x(), 1e-12);  // -0.25 + 2·0.5 = 0.75
    EXPECT_NEAR(w.y, ref.y(), 1e-12);
    EXPECT_NEAR(w.z, ref.z(), 1e-12);
    EXPECT_NEAR(w.x, 0.75, 1e-12);
}

TEST(VolumeLoader, FrustumTransformIsRefused) {
    auto g = test::makeBox(Coord(0), Coord(3), 1.0f);
    g->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(7)), /*taper=*/0.5, /*depth=*/2.0));
    ASSERT_FALSE(g->transform().isLinear());
    ASSERT_EQ(g->transform().mapType(), openvdb::math::NonlinearFrustumMap::mapType());
    const std::string path = test::writeVdb("frustum.vdb", {g});
    for (const char* request : {"", "density"}) {
        const std::string m = inputError([&] { loadVolume(path, request, Interpolation::Trilinear); });
        EXPECT_TRUE(contains(m, "frustum")) << "request '" << request << "': " << m;
        EXPECT_TRUE(contains(m, path)) << m;
    }
}

// ---------------------------------------------------------------------------------------
// Grid choice (scene.md `grid` row) and refusals.
// ---------------------------------------------------------------------------------------

TEST(VolumeLoader, DefaultPrefersDensityWhereverItIs) {
    const std::string path = test::writeVdb(
        "prefer.vdb", {test::makeBox(Coord(0), Coord(1), 4.0f, "temperature"), test::makeBox(Coord(0), Coord(1), 2.0f)});
    const LoadedVolume v = loadVolume(path, "", Interpolation::Trilinear);
    EXPECT_EQ(v.report.gridLabel, "density");
    EXPECT_EQ(densityAt(v, 0, 0, 0), 2.0);
    // An explicit request still picks the other.
    const LoadedVolume t = loadVolume(path, "temperature", Interpolation::Trilinear);
    EXPECT_EQ(t.report.gridLabel, "temperature");
    EXPECT_EQ(densityAt(t, 0, 0, 0), 4.0);
}

TEST(VolumeLoader, DefaultSkipsGridsItCannotRender) {
    // Names sorted like the file order, so that this test is only about the filters.
    openvdb::initialize();
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("a_vel");
    vel->tree().setValueOn(Coord(0), openvdb::Vec3s(1, 2, 3));
    auto ls = test::makeBox(Coord(0), Coord(1), 1.0f, "b_levelset");
    ls->setGridClass(openvdb::GRID_LEVEL_SET);
    auto empty = emptyFloat("c_empty");
    auto flags = openvdb::Int32Grid::create(0);
    flags->setName("d_flags");
    flags->tree().setValueOn(Coord(0), 7);
    auto staggered = test::makeBox(Coord(0), Coord(1), 1.0f, "e_staggered");
    staggered->setGridClass(openvdb::GRID_STAGGERED);
    auto dbl = openvdb::DoubleGrid::create(0.0);
    dbl->setName("f_double");  // class unknown (the default)
    dbl->tree().setValueOn(Coord(0), 6.0);
    auto fog = test::makeBox(Coord(0), Coord(1), 5.0f, "g_fog");

    const std::string path = test::writeVdb("filters.vdb", {vel, ls, empty, flags, staggered, dbl, fog});
    const LoadedVolume v = loadVolume(path, "", Interpolation::Trilinear);
    EXPECT_EQ(v.report.gridLabel, "f_double");
    EXPECT_EQ(v.report.grid.valueType, "double");
    EXPECT_EQ(densityAt(v, 0, 0, 0), 6.0);

    // Without the double grid, the fog grid is next in line.
    const std::string path2 = test::writeVdb("filters2.vdb", {vel, ls, empty, flags, staggered, fog});
    const LoadedVolume v2 = loadVolume(path2, "", Interpolation::Trilinear);
    EXPECT_EQ(v2.report.gridLabel, "g_fog");
    EXPECT_EQ(densityAt(v2, 0, 0, 0), 5.0);
}

TEST(VolumeLoader, DefaultIsTheFirstUsableGridInFileOrder) {
    // scene.md: "the first non-empty float/double grid ... in file order". Written zeta
    // first, alpha second: an alphabetical walk would take alpha.
    const std::string path = test::writeVdb(
        "first.vdb", {test::makeBox(Coord(0), Coord(1), 1.0f, "zeta"), test::makeBox(Coord(0), Coord(1), 2.0f, "alpha")});
    const LoadedVolume v = loadVolume(path, "", Interpolation::Trilinear);
    EXPECT_EQ(v.report.gridLabel, "zeta");
    EXPECT_EQ(densityAt(v, 0, 0, 0), 1.0);
}

TEST(VolumeLoader, RepeatedNamesAreSelectedByIndex) {
    const std::string path = test::writeVdb(
        "repeated.vdb", {test::makeBox(Coord(0), Coord(1), 1.0f), test::makeBox(Coord(10), Coord(12), 2.0f),
                         test::makeBox(Coord(-5), Coord(-4), 3.0f)});
    struct Case {
        const char* request;
        const char* label;
        int index;
        double value;
        int lo;
    };
    for (const Case& c : {Case{"", "density[0]", 0, 1, 0}, Case{"density", "density[0]", 0, 1, 0},
                          Case{"density[0]", "density[0]", 0, 1, 0}, Case{"density[1]", "density[1]", 1, 2, 10},
                          Case{"density[2]", "density[2]", 2, 3, -5}}) {
        const LoadedVolume v = loadVolume(path, c.request, Interpolation::Trilinear);
        EXPECT_EQ(v.report.gridLabel, c.label) << c.request;
        EXPECT_EQ(v.report.grid.nameIndex, c.index) << c.request;
        EXPECT_EQ(v.report.grid.sameNameCount, 3) << c.request;
        EXPECT_EQ(v.medium->geometry().activeLo[0], c.lo) << c.request;
        EXPECT_EQ(densityAt(v, c.lo, c.lo, c.lo), c.value) << c.request;
    }
    const std::string m = inputError([&] { loadVolume(path, "density[3]", Interpolation::Trilinear); });
    EXPECT_TRUE(contains(m, "density[3]")) << m;
    EXPECT_TRUE(contains(m, "density[2]")) << m;  // the list of grids uses labels

    // A repeated name other than density: the default takes name[0].
    const std::string p2 = test::writeVdb(
        "smoke2.vdb", {test::makeBox(Coord(0), Coord(1), 1.0f, "smoke"), test::makeBox(Coord(3), Coord(4), 2.0f, "smoke")});
    const LoadedVolume s = loadVolume(p2, "", Interpolation::Trilinear);
    EXPECT_EQ(s.report.gridLabel, "smoke[0]");
    EXPECT_EQ(densityAt(s, 0, 0, 0), 1.0);
}

TEST(VolumeLoader, UnknownNameListsTheGrids) {
    const std::string path = test::writeVdb(
        "unknown.vdb", {test::makeBox(Coord(0), Coord(1), 1.0f), test::makeBox(Coord(0), Coord(1), 1.0f, "temperature")});
    const std::string m = inputError([&] { loadVolume(path, "smoke", Interpolation::Trilinear); });
    EXPECT_TRUE(contains(m, "'smoke'")) << m;
    EXPECT_TRUE(contains(m, path)) << m;
    EXPECT_TRUE(contains(m, "density (float, fog volume)")) << m;
    EXPECT_TRUE(contains(m, "temperature (float, fog volume)")) << m;
}

TEST(VolumeLoader, LevelSetsAreRefused) {
    auto ls = test::makeBox(Coord(0), Coord(2), 0.5f, "surface");
    ls->setGridClass(openvdb::GRID_LEVEL_SET);
    const std::string only = test::writeVdb("levelset.vdb", {ls});
    for (const char* request : {"", "surface"}) {
        const std::string m = inputError([&] { loadVolume(only, request, Interpolation::Trilinear); });
        EXPECT_TRUE(contains(m, "level set")) << "request '" << request << "': " << m;
    }
    // A level set named density is refused, not silently replaced by another grid.
    auto dls = test::makeBox(Coord(0), Coord(2), 0.5f, "density");
    dls->setGridClass(openvdb::GRID_LEVEL_SET);
    const std::string both = test::writeVdb("density-ls.vdb", {test::makeBox(Coord(0), Coord(1), 1.0f, "smoke"), dls});
    const std::string m = inputError([&] { loadVolume(both, "", Interpolation::Trilinear); });
    EXPECT_TRUE(contains(m, "level set")) << m;
    EXPECT_TRUE(contains(m, "'density'")) << m;
}

TEST(VolumeLoader, NonScalarGridsAreRefusedNamingTheirType) {
    openvdb::initialize();
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    vel->tree().setValueOn(Coord(0), openvdb::Vec3s(1, 2, 3));
    auto flags = openvdb::Int32Grid::create(0);
    flags->setName("flags");
    flags->tree().setValueOn(Coord(0), 7);
    const std::string path = test::writeVdb("nonscalar.vdb", {vel, flags});

    const std::string mv = inputError([&] { loadVolume(path, "vel", Interpolation::Trilinear); });
    EXPECT_TRUE(contains(mv, "vec3s")) << mv;
    EXPECT_TRUE(contains(mv, "'vel'")) << mv;
    const std::string mi = inputError([&] { loadVolume(path, "flags", Interpolation::Trilinear); });
    EXPECT_TRUE(contains(mi, "int32")) << mi;
    const std::string md = inputError([&] { loadVolume(path, "", Interpolation::Trilinear); });
    EXPECT_TRUE(contains(md, "no scalar grid")) << md;
    EXPECT_TRUE(contains(md, "vel (vec3s, unknown)")) << md;
    EXPECT_TRUE(contains(md, "flags (int32, unknown)")) << md;
}

TEST(VolumeLoader, EmptyGridsLoadAsNoMediumWithAWarning) {
    // model.md §1 rev 3: an empty density grid is no error; an absent one still is.
    auto empty = emptyFloat("density");
    // Emptiness comes from the tree: an inactive value does not make a grid non-empty.
    empty->tree().setValueOff(Coord(3), 1.0f);
    const std::string path = test::writeVdb("empty.vdb", {empty});
    for (const char* request : {"", "density"}) {
        const LoadedVolume v = loadVolume(path, request, Interpolation::Trilinear);
        EXPECT_FALSE(v.medium) << request;
        EXPECT_EQ(v.report.gridLabel, "density");
        ASSERT_EQ(v.report.warnings.size(), 1u);
        EXPECT_TRUE(contains(v.report.warnings[0], "grid 'density' is empty")) << v.report.warnings[0];
        EXPECT_TRUE(contains(v.report.warnings[0], "the image is the background")) << v.report.warnings[0];
    }
    EXPECT_TRUE(contains(inputError([&] { loadVolume(path, "smoke", Interpolation::Trilinear); }), "no grid named"));
    // With no density grid the default skips empty grids and takes the first non-empty one...
    const std::string skip = test::writeVdb(
        "skip-empty.vdb", {emptyFloat("a"), test::makeBox(Coord(0), Coord(1), 2.0f, "b")});
    const LoadedVolume b = loadVolume(skip, "", Interpolation::Trilinear);
    EXPECT_EQ(b.report.gridLabel, "b");
    EXPECT_TRUE(b.medium);
    // ... and when all of them are empty, the first: its frame is the background.
    const std::string none = test::writeVdb("all-empty.vdb", {emptyFloat("a"), emptyFloat("b")});
    const LoadedVolume a = loadVolume(none, "", Interpolation::Trilinear);
    EXPECT_EQ(a.report.gridLabel, "a");
    EXPECT_FALSE(a.medium);
}

TEST(VolumeLoader, ALevelSetReadAsFogFollowsItsSignedDistance) {
    // A sphere level set made by OpenVDB: radius 2, centre (0.5, 0, 0), voxel 0.1, half
    // band 3 voxels (background 0.3). model.md §8: as fog, d = clamp(−sdf / w, 0, 1) with w
    // the interior half band, sdf = |x − c| − R analytically.
    auto ls = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(2.0f, openvdb::Vec3f(0.5f, 0, 0), 0.1f, 3.0f);
    ls->setName("surface");
    const std::string path = test::writeVdb("sphere-ls.vdb", {ls});
    for (const char* request : {"", "surface"})
        EXPECT_TRUE(contains(inputError([&] { loadVolume(path, request, Interpolation::Trilinear); }), "--levelset fog"))
            << request;
    const LoadedVolume v = loadVolume(path, "", Interpolation::Trilinear, LevelSetMode::Fog);
    ASSERT_TRUE(v.medium);
    auto sampler = test::sparseOf(v).sampler();
    const double w = 0.3;
    int ramp = 0;
    for (int i = -30; i <= 30; ++i) {
        for (int j : {0, 7, -13}) {
            const openvdb::Vec3d x = ls->indexToWorld(openvdb::Vec3d(i + 5, j, 0));  // centre at index x = 5
            const double sdf = (x - openvdb::Vec3d(0.5, 0, 0)).length() - 2.0;
            const double expected = std::clamp(-sdf / w, 0.0, 1.0);
            EXPECT_NEAR(sampler.voxel(i + 5, j, 0), expected, 2e-3) << "voxel " << i + 5 << ", " << j << ", sdf " << sdf;
            ramp += expected > 0 && expected < 1;
        }
    }
    EXPECT_GE(ramp, 10) << "the points cross the ramp";
    // The medium spans the sphere: ±20 voxels around index (5, 0, 0), and one voxel more at most.
    const MediumGeometry& g = v.medium->geometry();
    EXPECT_GE(g.activeLo[0], 5 - 21);
    EXPECT_LE(g.activeHi[0], 5 + 21);
    EXPECT_EQ(v.report.grid.gridClass, "level set");
}

TEST(VolumeLoader, MissingAndUnreadableFilesAreInputErrors) {
    const std::string missing = test::tempDir() + "/no-such-file.vdb";
    EXPECT_TRUE(contains(inputError([&] { loadVolume(missing, "", Interpolation::Trilinear); }), missing));
    EXPECT_TRUE(contains(inputError([&] { loadVolume(test::tempDir(), "", Interpolation::Trilinear); }), "directory"));
    const std::string text = test::tempDir() + "/not-a-vdb.vdb";
    { std::ofstream(text) << "this is not a VDB file\n"; }
    EXPECT_TRUE(contains(inputError([&] { loadVolume(text, "", Interpolation::Trilinear); }), text));
}

}  // namespace
