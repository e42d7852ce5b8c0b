/// @file SourceBounds_test.cpp
/// Brightness no 32-bit float can hold (issue #23 item 5) is refused once the grids are
/// read and before the render, naming the flag that causes it: emission scaled or
/// coloured past the float range, a physical blackbody at absurd temperatures, a point
/// light of 3e38 W/sr seen from half a voxel. Sane values of the same terms still render.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

using test::CliRun;

/// At a size whose render would take many seconds, so a refusal after it fails the time.
CliRun renderBig(const test::GuardBox& box, const std::string& flags) {
    return test::runIn(box.dir.path(), box.render("-o o.exr " + flags, "4000x3000"));
}

TEST(SourceBounds, ImpossibleEmissionIsRefusedBeforeTheRenderNamingItsFlag) {
    test::GuardBox box;
    struct Case {
        std::string flags;
        std::vector<std::string> says;
    };
    for (const Case& c :
         {Case{"--emission-grid density --emission-scale 1e308", {"--emission-scale", "1e+308", "lower --emission-scale"}},
          Case{"--emission-grid density --emission-color 1e308", {"--emission-color", "1e+308"}},
          Case{"--emission-grid density --temperature-grid density --blackbody-mode physical --temperature-scale 1e300",
               {"--temperature-scale", "1e+300", "K"}},
          Case{"--emission-grid density --temperature-grid density --temperature-scale 1e30 --emission-scale 1e38",
               {"blackbody", "--emission-scale"}},
          // A forward-scattering phase (max p = 15.1 at g = 0.9) and a light half a voxel away.
          Case{"--g 0.9 --point-light 3,3,3,3e38", {"point light #1", "3e+38", "half a voxel", "intensity"}},
          Case{"--g 0.9 --light 0,1,0,1 --point-light 3,3,3,1 --point-light 2,2,2,1e38,1,1",
               {"point light #2", "1e+38"}}}) {
        const CliRun r = renderBig(box, c.flags);
        EXPECT_TRUE(test::refusedWith(r, 2, c.says, 10)) << c.flags;
        EXPECT_FALSE(test::contains(r.err, "lower the irradiance, background or coefficients")) << r.err;
    }
    EXPECT_TRUE(test::leftNothingIn(box.dir.path()));
}

TEST(SourceBounds, BrightButRepresentableSourcesRender) {
    test::GuardBox box;
    for (const std::string flags : {"--emission-grid density --emission-scale 1e30",
                                    "--emission-grid density --temperature-grid density --blackbody-mode physical",
                                    "--point-light 3,3,3,1e20"}) {
        const CliRun r = test::runIn(box.dir.path(), box.render("-o o.exr " + flags));
        EXPECT_EQ(r.code, 0) << flags << ": " << r.err;
    }
}

}  // namespace
}  // namespace vdbmarch
