/// @file GridRoles_test.cpp
/// The roles `info` and the render's hint give grids, by the names and types Houdini
/// (pyro: density, temperature, flame, heat, Cd, vel), Blender (Mantaflow: density, flame,
/// heat, temperature, color_r/g/b, velocity) and EmberGen (smoke, temperature, flames,
/// fuel) write; and the flags the hint offers.
#include <gtest/gtest.h>

#include "vdbmarch/pipeline/io/openvdb/GridRoles.h"

namespace vdbmarch {
namespace {

GridEntry grid(const std::string& name, const std::string& type = "float") {
    GridEntry g;
    g.name = name;
    g.valueType = type;
    g.gridClass = "fog volume";
    return g;
}

TEST(GridRoles, NamesAndTypesOfTheCommonTools) {
    EXPECT_EQ(likelyRole(grid("density")), GridRole::Density);
    EXPECT_EQ(likelyRole(grid("smoke")), GridRole::Density);
    EXPECT_EQ(likelyRole(grid("flame")), GridRole::Emission);
    EXPECT_EQ(likelyRole(grid("Flames")), GridRole::Emission);
    EXPECT_EQ(likelyRole(grid("temperature", "double")), GridRole::Temperature);
    EXPECT_EQ(likelyRole(grid("heat")), GridRole::Temperature);
    EXPECT_EQ(likelyRole(grid("Cd", "vec3s")), GridRole::Color);
    EXPECT_EQ(likelyRole(grid("color_g")), GridRole::Color);
    EXPECT_EQ(likelyRole(grid("vel", "vec3s")), GridRole::Velocity);
    EXPECT_EQ(likelyRole(grid("velocity", "vec3d")), GridRole::Velocity);
    EXPECT_EQ(likelyRole(grid("vel.x")), GridRole::Velocity);
    // The type must fit: a scalar Cd or an int temperature says nothing.
    EXPECT_EQ(likelyRole(grid("Cd")), GridRole::None);
    EXPECT_EQ(likelyRole(grid("temperature", "int32")), GridRole::None);
    EXPECT_EQ(likelyRole(grid("fuel")), GridRole::None);
    EXPECT_EQ(likelyRole(grid("phi_obstacle")), GridRole::None);
}

TEST(GridRoles, TheFlagsThatWouldRenderTheFire) {
    // Houdini pyro.
    EXPECT_EQ(fireFlags({grid("density"), grid("temperature"), grid("flame"), grid("Cd", "vec3s"), grid("vel", "vec3s")}),
              "--emission-grid flame --temperature-grid temperature --color-grid Cd");
    // Blender, whose flame is empty in the first frames: its emission grid instead.
    const std::vector<GridEntry> blender = {grid("density"), grid("flame"),   grid("temperature"), grid("emission"),
                                            grid("color_r"), grid("color_g"), grid("color_b")};
    EXPECT_EQ(fireFlags(blender, {false, true}),
              "--emission-grid emission --temperature-grid temperature --color-grid color_r,color_g,color_b");
    // A temperature alone glows where it is hot: it is its own emission.
    EXPECT_EQ(fireFlags({grid("density"), grid("heat")}), "--emission-grid heat --temperature-grid heat");
    // Two of three colour channels are no colour; smoke alone has no fire.
    EXPECT_EQ(fireFlags({grid("density"), grid("color_r"), grid("color_g")}), "");
    EXPECT_EQ(fireFlags({grid("density"), grid("vel", "vec3s")}), "");
}

}  // namespace
}  // namespace vdbmarch
