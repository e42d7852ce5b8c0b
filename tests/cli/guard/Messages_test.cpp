/// @file Messages_test.cpp
/// Messages that point the right way (issue #23 item 6): a light of an unknown type is
/// named as its type, not as a field the directional light lacks; -v on an empty grid
/// names no traversal and no budget of nothing; a level set that --levelset fog empties
/// is said to be one, with the file's own voxel count.
#include <gtest/gtest.h>

#include <string>

#include "cli/PipelineTestSupport.h"
#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

using test::CliRun;
using test::q;

TEST(Messages, AnUnknownLightTypeIsNamedAsTheType) {
    test::GuardBox box;
    struct Case {
        std::string light, says;
    };
    for (const Case& c : {Case{R"({"type": "Point", "position": [1, 2, 3], "intensity": 1})", "(did you mean 'point'?)"},
                          Case{R"({"type": "spot", "position": [1, 2, 3], "intensity": 1})", "directional or point"},
                          Case{R"({"type": "Directional", "dir": [0, 1, 0]})", "(did you mean 'directional'?)"}}) {
        test::writeFile(box.dir.file("shot.json"), R"({"lights": [{"type": "directional"}, )" + c.light + "]}");
        const CliRun r = test::runIn(box.dir.path(), box.render("-o o.exr --scene shot.json"));
        EXPECT_TRUE(test::refusedWith(r, 2, {"lights[1].type", "is not a light type", c.says})) << c.light;
        EXPECT_FALSE(test::contains(r.err, "unknown field")) << r.err;
    }
}

TEST(Messages, VerboseOnAnEmptyGridNamesNoTraversal) {
    test::GuardBox box;
    test::writeGridFile(box.dir.file("empty.vdb"), test::makeEmptyDensity());
    const CliRun r = test::runIn(box.dir.path(), "render empty.vdb -o o.exr --res 16x16 -v");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(test::contains(r.err, "traversal: none (the grid is empty")) << r.err;
    EXPECT_FALSE(test::contains(r.err, "traversal: ;")) << r.err;
    EXPECT_FALSE(test::contains(r.err, "budget 0.0 MiB")) << r.err;
}

TEST(Messages, ALevelSetFogEmptiesIsSaidToBeOne) {
    test::GuardBox box;
    // 32³ active voxels, every one outside the surface (distance 0.5 > 0): no interior.
    auto grid = openvdb::FloatGrid::create(1.0f);
    grid->setName("surface");
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    grid->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(31)), 0.5f, true);
    grid->tree().voxelizeActiveTiles();
    test::writeGridFile(box.dir.file("ls.vdb"), grid);
    const CliRun r = test::runIn(box.dir.path(), "render ls.vdb --levelset fog -o o.exr --res 16x16");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(test::contains(r.err, "grid 'surface' is a level set whose 32768 active voxels hold no interior")) << r.err;
    EXPECT_FALSE(test::contains(r.err, "no active voxels")) << r.err;
}

}  // namespace
}  // namespace vdbmarch
