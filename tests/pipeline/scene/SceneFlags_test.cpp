/// @file SceneFlags_test.cpp
/// Flag values: what parses, and that every malformed text is a usage error naming it.
#include <gtest/gtest.h>

#include "pipeline/scene/SceneTestSupport.h"

#include <cmath>
#include <limits>
#include <ostream>
#include <type_traits>
#include <variant>

#include <fmt/format.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/scene/SceneFlags.h"

namespace vdbmarch {
inline void PrintTo(const Vec3& v, std::ostream* os) { *os << "(" << v.x << ", " << v.y << ", " << v.z << ")"; }
}  // namespace vdbmarch

namespace {

using namespace vdbmarch;

using test::usageMessage;

TEST(SceneFlags, Vec3) {
    EXPECT_EQ(parseVec3Flag("--eye", "1,2,3"), Vec3(1, 2, 3));
    EXPECT_EQ(parseVec3Flag("--eye", "-1.5, 2e3 ,+0.25"), Vec3(-1.5, 2000, 0.25));
    EXPECT_EQ(usageMessage([] { parseVec3Flag("--eye", "1,,2"); }),
              "--eye '1,,2' is not x,y,z (three finite numbers)");
    for (const char* bad : {"1,2", "1,2,3,", ",1,2,3", "1,2,3,4", "abc", "", "nan,0,0", "inf,0,0", "1,2,3x",
                            "0x1,0,0", "1e400,0,0", "1 2 3", "1;2;3", "1e,2,3"}) {
        const std::string m = usageMessage([&] { parseVec3Flag("--lookat", bad); });
        EXPECT_EQ(m.rfind(std::string("--lookat '") + bad + "'", 0), 0u) << bad << " -> " << m;
    }
}

TEST(SceneFlags, Rgb) {
    EXPECT_EQ(parseRgbFlag("--sigma-s", "2"), Rgb(2));
    EXPECT_EQ(parseRgbFlag("--sigma-s", "0.1,0.2,0.3"), Rgb(0.1, 0.2, 0.3));
    EXPECT_EQ(parseRgbFlag("--background", "-1"), Rgb(-1));  // syntax only: the range is validateScene's
    EXPECT_EQ(usageMessage([] { parseRgbFlag("--background", "1,2"); }),
              "--background '1,2' is not r,g,b or one finite number");
    for (const char* bad : {"", "red", "1,2,3,4", "1,,3", "nan"})
        EXPECT_NE(usageMessage([&] { parseRgbFlag("--sigma-a", bad); }).find("--sigma-a"), std::string::npos) << bad;
}

const std::size_t kDirectional = LightSpec(DirectionalLightSpec{}).index();
const std::size_t kPoint = LightSpec(PointLightSpec{}).index();

DirectionalLightSpec directionalFlag(const std::string& text) {
    return std::get<DirectionalLightSpec>(parseLightFlag(kDirectional, text));
}

TEST(SceneFlags, Light) {
    const DirectionalLightSpec a = directionalFlag("0,0,2,1,2,3");
    EXPECT_EQ(a.dir, Vec3(0, 0, 1));
    EXPECT_EQ(a.irradiance, Rgb(1, 2, 3));
    const DirectionalLightSpec b = directionalFlag("3,0,-4,5");
    EXPECT_NEAR(b.dir.x, 0.6, 1e-15);
    EXPECT_NEAR(b.dir.z, -0.8, 1e-15);
    EXPECT_EQ(b.dir.y, 0);
    EXPECT_EQ(b.irradiance, Rgb(5));
    EXPECT_EQ(directionalFlag("1e300,0,0,1").dir, Vec3(1, 0, 0));  // |dir|^2 overflows

    EXPECT_EQ(usageMessage([] { directionalFlag("0,0,0,1"); }), "--light '0,0,0,1' has a zero direction");
    EXPECT_EQ(usageMessage([] { directionalFlag("0,1,0,1,-2,1"); }), "--light '0,1,0,1,-2,1' has a negative irradiance");
    for (const char* bad : {"0,1,0", "0,1,0,1,2", "0,1,0,1,2,3,4", "0,1,0,x", ""})
        EXPECT_EQ(usageMessage([&] { directionalFlag(bad); }),
                  std::string("--light '") + bad + "' is not X,Y,Z,R,G,B or X,Y,Z,E (finite numbers)");
}

TEST(SceneFlags, PointLight) {
    // A position is not a direction: neither normalised nor refused at the origin.
    const PointLightSpec a = std::get<PointLightSpec>(parseLightFlag(kPoint, "0,0,2,1,2,3"));
    EXPECT_EQ(a.position, Vec3(0, 0, 2));
    EXPECT_EQ(a.intensity, Rgb(1, 2, 3));
    const PointLightSpec b = std::get<PointLightSpec>(parseLightFlag(kPoint, "0,0,0,5"));
    EXPECT_EQ(b.position, Vec3(0));
    EXPECT_EQ(b.intensity, Rgb(5));
    EXPECT_EQ(usageMessage([] { parseLightFlag(kPoint, "0,1,0,-1"); }), "--point-light '0,1,0,-1' has a negative intensity");
    EXPECT_EQ(usageMessage([] { parseLightFlag(kPoint, "0,1,0"); }),
              "--point-light '0,1,0' is not X,Y,Z,R,G,B or X,Y,Z,I (finite numbers: world position, intensity in W/sr)");
}

TEST(SceneFlags, Res) {
    EXPECT_EQ(parseResFlag("--res", "640x360"), std::make_pair(640, 360));
    EXPECT_EQ(parseResFlag("--res", "1X65536"), std::make_pair(1, 65536));
    EXPECT_EQ(usageMessage([] { parseResFlag("--res", "0x360"); }),
              "--res '0x360' is not WxH with W and H integers in [1, 65536]");
    for (const char* bad : {"640x", "x360", "640", "640x360x2", "640.5x360", "-640x360", "+640x360", "65537x1",
                            "640*360", "", "1e3x2", "99999999999x1"}) {
        const std::string m = usageMessage([&] { parseResFlag("--res", bad); });
        EXPECT_EQ(m.rfind(std::string("--res '") + bad + "' is not WxH", 0), 0u) << bad << " -> " << m;
    }
}

TEST(SceneFlags, NumberAndInteger) {
    EXPECT_EQ(parseNumberFlag("--g", "-0.3"), -0.3);
    EXPECT_EQ(parseNumberFlag("--step", "1e-2"), 0.01);
    for (const char* bad : {"", "nan", "inf", "-inf", "0x10", "1.5s", "1,5", "--1"})
        EXPECT_EQ(usageMessage([&] { parseNumberFlag("--fov", bad); }),
                  std::string("--fov '") + bad + "' is not a finite number");

    EXPECT_EQ(parseIntegerFlag("--seed", "4294967295", 0, 4294967295LL), 4294967295LL);
    EXPECT_EQ(parseIntegerFlag("--spp", "16", 1, 1 << 20), 16);
    EXPECT_EQ(usageMessage([] { parseIntegerFlag("--spp", "1.5", 1, 8); }), "--spp '1.5' is not an integer");
    EXPECT_EQ(usageMessage([] { parseIntegerFlag("--seed", "-1", 0, 4294967295LL); }),
              "--seed -1 is out of range [0, 4294967295]");
    constexpr long long kMax = std::numeric_limits<long long>::max();  // strtoll clamps to it
    EXPECT_EQ(usageMessage([] { parseIntegerFlag("--seed", "99999999999999999999", 0, kMax); }),
              fmt::format("--seed 99999999999999999999 is out of range [0, {}]", kMax));
    for (const char* bad : {"", "-", "1e3", "0x10", "7 samples"})
        EXPECT_EQ(usageMessage([&] { parseIntegerFlag("--spp", bad, 1, 8); }),
                  std::string("--spp '") + bad + "' is not an integer");
}

}  // namespace
