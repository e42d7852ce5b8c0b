/// @file GridCatalog_test.cpp
/// The grid list of a file (names, name[N], types, classes, half storage, transforms) and
/// the lookup of a `--grid` request. All checks are exact string / integer comparisons.
#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <openvdb/math/Transform.h>
#include "vdbmarch/core/openvdb/Grids.h"

#include "support/TestVolumes.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"
#include "vdbmarch/pipeline/io/openvdb/VdbFile.h"
#include "support/SharedData.h"

namespace {

using namespace vdbmarch;
using openvdb::Coord;

GridEntry entry(const std::string& name, int index = 0, int count = 1, const std::string& type = "float",
                const std::string& cls = "fog volume", bool half = false) {
    GridEntry e;
    e.name = name;
    e.nameIndex = index;
    e.sameNameCount = count;
    e.valueType = type;
    e.gridClass = cls;
    e.halfStored = half;
    return e;
}

TEST(GridCatalog, Label) {
    EXPECT_EQ(entry("density").label(), "density");
    EXPECT_EQ(entry("density", 0, 3).label(), "density[0]");
    EXPECT_EQ(entry("density", 2, 3).label(), "density[2]");
    EXPECT_EQ(entry("").label(), "");
    EXPECT_EQ(entry("", 1, 2).label(), "[1]");
}

TEST(GridCatalog, Describe) {
    EXPECT_EQ(entry("density").describe(), "density (float, fog volume)");
    EXPECT_EQ(entry("density", 1, 2).describe(), "density[1] (float, fog volume)");
    EXPECT_EQ(entry("density", 0, 1, "float", "fog volume", true).describe(), "density (float as half, fog volume)");
    EXPECT_EQ(entry("vel", 0, 1, "vec3s", "staggered").describe(), "vel (vec3s, staggered)");
    // An unnamed grid is shown as "" so that the message does not read "grid  (...)".
    EXPECT_EQ(entry("", 0, 1, "float", "level set").describe(), "\"\" (float, level set)");

    EXPECT_EQ(describeGrids({}), "none");
    EXPECT_EQ(describeGrids({entry("a"), entry("b", 0, 1, "vec3s", "unknown")}),
              "a (float, fog volume), b (vec3s, unknown)");
}

TEST(GridCatalog, ScalarAndLevelSetPredicates) {
    EXPECT_TRUE(entry("a", 0, 1, "float").isScalar());
    EXPECT_TRUE(entry("a", 0, 1, "double").isScalar());
    for (const char* t : {"half", "int32", "int64", "bool", "vec3s", "vec3d", "mask", "ptdataidx32"})
        EXPECT_FALSE(entry("a", 0, 1, t).isScalar()) << t;
    EXPECT_TRUE(entry("a", 0, 1, "float", "level set").isLevelSet());
    for (const char* c : {"fog volume", "unknown", "staggered"})
        EXPECT_FALSE(entry("a", 0, 1, "float", c).isLevelSet()) << c;
}

TEST(GridCatalog, FindGrid) {
    const std::vector<GridEntry> grids = {
        entry("a", 0, 2),    // 0
        entry("a", 1, 2),    // 1
        entry("b"),          // 2
        entry("c[1]"),       // 3: a name that looks like an index
        entry("d", 0, 3),    // 4
        entry("d", 1, 3),    // 5
        entry("d", 2, 3),    // 6
        entry(""),           // 7: unnamed
    };
    EXPECT_EQ(findGrid(grids, "a"), 0);  // a bare repeated name is name[0]
    EXPECT_EQ(findGrid(grids, "a[0]"), 0);
    EXPECT_EQ(findGrid(grids, "a[1]"), 1);
    EXPECT_EQ(findGrid(grids, "a[2]"), -1);
    EXPECT_EQ(findGrid(grids, "b"), 2);
    EXPECT_EQ(findGrid(grids, "b[0]"), 2);
    EXPECT_EQ(findGrid(grids, "b[1]"), -1);
    EXPECT_EQ(findGrid(grids, "c[1]"), 3);  // the literal name wins when no grid "c" exists
    EXPECT_EQ(findGrid(grids, "c"), -1);
    EXPECT_EQ(findGrid(grids, "d[2]"), 6);
    EXPECT_EQ(findGrid(grids, "d"), 4);
    EXPECT_EQ(findGrid(grids, ""), 7);
    for (const char* bad : {"A", "a[", "a[]", "a[x]", "a[-1]", "a[1", "a [1]", "e", "[0]x", "a[99999999999]"})
        EXPECT_EQ(findGrid(grids, bad), -1) << bad;
    EXPECT_EQ(findGrid({}, "density"), -1);
}

TEST(GridCatalog, DefaultGridFollowsSceneMdsRule) {
    auto pick = [](const std::vector<GridEntry>& g, LevelSetMode m, std::vector<int> empty = {}) {
        std::vector<std::size_t> asked;
        const DefaultGrid d = chooseDefaultGrid(g, m, [&](std::size_t i) {
            asked.push_back(i);
            return std::find(empty.begin(), empty.end(), int(i)) != empty.end();
        });
        return std::make_pair(d, asked);
    };
    const GridEntry vel = entry("vel", 0, 1, "vec3s", "unknown"), ls = entry("surface", 0, 1, "float", "level set");
    // 'density' wins without any tree read.
    auto [d, asked] = pick({vel, entry("smoke"), entry("density")}, LevelSetMode::Refuse);
    EXPECT_EQ(d.index, 2);
    EXPECT_TRUE(asked.empty());
    // Else the first non-empty fog grid, asking only of candidates, in file order.
    std::tie(d, asked) = pick({vel, ls, entry("a"), entry("b")}, LevelSetMode::Refuse, {2});
    EXPECT_EQ(d.index, 3);
    EXPECT_EQ(asked, (std::vector<std::size_t>{2, 3}));
    EXPECT_TRUE(d.sawLevelSet);
    // A level set counts as fog under LevelSetMode::Fog.
    EXPECT_EQ(pick({vel, ls}, LevelSetMode::Fog).first.index, 1);
    // All empty: the first, rendered as the background.
    std::tie(d, asked) = pick({entry("a"), entry("b")}, LevelSetMode::Refuse, {0, 1});
    EXPECT_EQ(d.index, 0);
    EXPECT_TRUE(d.allEmpty);
    // None: -1, saying whether refused level sets were all there was.
    EXPECT_EQ(pick({vel, ls}, LevelSetMode::Refuse).first.index, -1);
    EXPECT_TRUE(pick({vel, ls}, LevelSetMode::Refuse).first.sawLevelSet);
    EXPECT_FALSE(pick({vel}, LevelSetMode::Refuse).first.sawLevelSet);
}

TEST(GridCatalog, UniqueReadName) {
    EXPECT_EQ(uniqueReadName(entry("density")), "density");
    EXPECT_EQ(uniqueReadName(entry("density", 2, 3)), "density[2]");
}

class GridCatalogFile : public ::testing::Test {
protected:
    static std::string writeMultiGridFile() {
        openvdb::initialize();
        auto halfDensity = test::makeBox(Coord(0), Coord(1), 1.0f);
        halfDensity->setSaveFloatAsHalf(true);
        auto density = test::makeBox(Coord(0), Coord(2), 2.0f);
        auto temperature = openvdb::DoubleGrid::create(0.0);
        temperature->setName("temperature");
        temperature->tree().setValueOn(Coord(0), 300.0);
        auto vel = openvdb::Vec3SGrid::create();
        vel->setName("vel");
        vel->setGridClass(openvdb::GRID_STAGGERED);
        vel->tree().setValueOn(Coord(0), openvdb::Vec3s(1, 0, 0));
        auto flags = openvdb::Int32Grid::create(0);
        flags->setName("flags");
        flags->tree().setValueOn(Coord(0), 3);
        auto ls = test::makeBox(Coord(0), Coord(1), 0.1f, "surface");
        ls->setGridClass(openvdb::GRID_LEVEL_SET);
        auto frustum = test::makeBox(Coord(0), Coord(1), 1.0f, "frustum");
        frustum->setTransform(openvdb::math::Transform::createFrustumTransform(
            openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(3)), 0.5, 2.0));
        auto unnamed = test::makeBox(Coord(0), Coord(1), 1.0f, "");
        auto density3 = test::makeBox(Coord(5), Coord(6), 3.0f);
        return test::writeVdb("catalog.vdb",
                              {halfDensity, density, temperature, vel, flags, ls, frustum, unnamed, density3});
    }
};

TEST_F(GridCatalogFile, ReadsEveryGrid) {
    const std::vector<GridEntry> g = readGridCatalog(writeMultiGridFile());
    ASSERT_EQ(g.size(), 9u);
    struct Expect {
        const char* label;
        const char* name;
        int index, count;
        const char* type;
        const char* cls;
        bool half, linear;
        float value;  ///< held by the density grids, to tell them apart
    };
    const Expect want[] = {
        {"density[0]", "density", 0, 3, "float", "fog volume", true, true, 1.0f},
        {"density[1]", "density", 1, 3, "float", "fog volume", false, true, 2.0f},
        {"density[2]", "density", 2, 3, "float", "fog volume", false, true, 3.0f},
        {"temperature", "temperature", 0, 1, "double", "unknown", false, true, 0},
        {"vel", "vel", 0, 1, "vec3s", "staggered", false, true, 0},
        {"flags", "flags", 0, 1, "int32", "unknown", false, true, 0},
        {"surface", "surface", 0, 1, "float", "level set", false, true, 0},
        {"frustum", "frustum", 0, 1, "float", "fog volume", false, false, 0},
        {"", "", 0, 1, "float", "fog volume", false, true, 0},
    };
    for (const Expect& w : want) {
        SCOPED_TRACE(std::string("grid '") + w.label + "'");
        const int i = findGrid(g, w.label);
        ASSERT_GE(i, 0);
        EXPECT_EQ(g[i].label(), w.label);
        EXPECT_EQ(g[i].name, w.name);
        EXPECT_EQ(g[i].nameIndex, w.index);
        EXPECT_EQ(g[i].sameNameCount, w.count);
        EXPECT_EQ(g[i].valueType, w.type);
        EXPECT_EQ(g[i].gridClass, w.cls);
        EXPECT_EQ(g[i].halfStored, w.half);
        EXPECT_EQ(g[i].linearTransform, w.linear);
    }
    EXPECT_EQ(uniqueReadName(g[findGrid(g, "density[2]")]), "density[2]");
}

TEST_F(GridCatalogFile, NameIndexCountsSameNamedGridsInFileOrder) {
    // density[N] is the N-th grid named density as written (values 1, 2, 3), even with
    // other grids between them.
    const std::string path = writeMultiGridFile();
    const std::vector<GridEntry> g = readGridCatalog(path);
    openvdb::io::File file(path);
    file.open();
    const std::pair<const char*, float> cases[] = {{"density[0]", 1.0f}, {"density[1]", 2.0f}, {"density[2]", 3.0f}};
    for (const auto& [label, value] : cases) {
        const int i = findGrid(g, label);
        ASSERT_GE(i, 0) << label;
        auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid(uniqueReadName(g[i])));
        ASSERT_TRUE(grid) << label;
        const Coord at = value == 3.0f ? Coord(5) : Coord(0);
        EXPECT_EQ(grid->tree().getValue(at), value) << label;
    }
}

TEST(GridCatalog, ListsGridsInFileOrderNotAlphabetically) {
    // scene.md: the default is the first usable grid "in file order", and name[N] counts
    // "in file order"; `info` lists the catalog. Names chosen so that sorting would differ.
    const std::string path =
        test::writeVdb("file-order.vdb", {test::makeBox(Coord(0), Coord(1), 1.0f, "zeta"),
                                          test::makeBox(Coord(0), Coord(1), 1.0f, "alpha"),
                                          test::makeBox(Coord(0), Coord(1), 1.0f, "mid")});
    // The fixture: the descriptors really are on disk in that order.
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_LT(bytes.find("zeta"), bytes.find("alpha"));
    ASSERT_LT(bytes.find("alpha"), bytes.find("mid"));

    const std::vector<GridEntry> g = readGridCatalog(path);
    ASSERT_EQ(g.size(), 3u);
    EXPECT_EQ(g[0].name, "zeta");
    EXPECT_EQ(g[1].name, "alpha");
    EXPECT_EQ(g[2].name, "mid");
}

TEST(GridCatalog, UnreadableFilesAreInputErrors) {
    auto kindOf = [](const std::string& path) {
        try {
            readGridCatalog(path);
        } catch (const Error& e) {
            return e.kind() == ErrorKind::Input && std::string(e.what()).find(path) != std::string::npos;
        }
        return false;
    };
    EXPECT_TRUE(kindOf(test::tempDir() + "/missing-catalog.vdb"));
    EXPECT_TRUE(kindOf(test::tempDir()));
    const std::string junk = test::tempDir() + "/junk-catalog.vdb";
    { std::ofstream(junk, std::ios::binary) << std::string(300, '\x42'); }
    EXPECT_TRUE(kindOf(junk));
}

TEST(GridCatalog, RealHoudiniFileWithThreeDensityGrids) {
    const std::string path = test::sharedVdb("houdini20.5_three_grids_same_name_density.vdb");
    if (!std::filesystem::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data not found: " << path;
    const std::vector<GridEntry> g = readGridCatalog(path);
    ASSERT_EQ(g.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(g[i].name, "density");  // the on-disk "density\x1e<i>" suffix is stripped
        EXPECT_EQ(g[i].nameIndex, i);
        EXPECT_EQ(g[i].sameNameCount, 3);
        EXPECT_EQ(g[i].label(), "density[" + std::to_string(i) + "]");
        EXPECT_EQ(g[i].valueType, "float");
        EXPECT_EQ(g[i].gridClass, "fog volume");
    }
}

TEST(GridCatalog, RealBlenderCacheWith24Grids) {
    const std::string path = test::sharedVdb("blender_mantaflow_smoke_lib8_24grids_0001.vdb");
    if (!std::filesystem::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data not found: " << path;
    const std::vector<GridEntry> g = readGridCatalog(path);
    ASSERT_EQ(g.size(), 24u);
    const int density = findGrid(g, "density");
    ASSERT_GE(density, 0);
    EXPECT_EQ(g[density].valueType, "float");
    EXPECT_TRUE(g[density].halfStored);
    EXPECT_EQ(g[density].gridClass, "fog volume");
    const int flags = findGrid(g, "flags");
    ASSERT_GE(flags, 0);
    EXPECT_EQ(g[flags].valueType, "int32");
    const int vel = findGrid(g, "velocity");
    ASSERT_GE(vel, 0);
    EXPECT_EQ(g[vel].valueType, "vec3s");
    const int phi = findGrid(g, "phi_obstacle");
    ASSERT_GE(phi, 0);
    EXPECT_TRUE(g[phi].isLevelSet());
    for (const auto& e : g) EXPECT_EQ(e.sameNameCount, 1) << e.name;  // all names unique
}

}  // namespace
