/// @file SceneJson_test.cpp
/// The scene file contract of scene.md: exact values, defaults, every error, round trip.
#include <gtest/gtest.h>

#include "pipeline/scene/SceneTestSupport.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <type_traits>
#include <variant>

#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch {
inline void PrintTo(const Vec3& v, std::ostream* os) { *os << "(" << v.x << ", " << v.y << ", " << v.z << ")"; }
}  // namespace vdbmarch

namespace {

using namespace vdbmarch;
namespace fs = std::filesystem;

const char* kExample = R"({
  "vdb": "smoke.0042.vdb",
  "grid": "density",
  "camera": {
    "eye": [0.3, -0.2, 4.1],
    "lookat": [0.3, -0.2, 0.1],
    "up": [0, 1, 0],
    "fov": 40,
    "width": 640,
    "height": 360
  },
  "medium": {
    "sigma_a": [0.5, 0.5, 0.5],
    "sigma_s": [4.0, 5.0, 6.0],
    "g": 0.3,
    "density_scale": 1.0
  },
  "lights": [
    { "type": "directional", "dir": [0.577, 0.577, 0.577], "irradiance": [3, 3, 3] }
  ],
  "background": [0, 0, 0],
  "render": {
    "step": 0.5,
    "shadow_step": 1.0,
    "shadow_estimator": "exact",
    "spp": 1,
    "seed": 0,
    "traversal": "auto",
    "interpolation": "trilinear",
    "min_transmittance": 1e-4
  }
})";

Scene parse(const std::string& text, const std::string& dir = "/scenes") {
    return sceneFromJson(text, dir, "scene.json");
}

using test::usageMessage;

std::string parseError(const std::string& text) {
    return usageMessage([&] { parse(text); });
}

void expectSameScene(const Scene& a, const Scene& b) {
    EXPECT_EQ(a.vdb, b.vdb);
    EXPECT_EQ(a.grid, b.grid);
    EXPECT_EQ(a.camera.eye, b.camera.eye);
    EXPECT_EQ(a.camera.lookat, b.camera.lookat);
    EXPECT_EQ(a.camera.up, b.camera.up);
    EXPECT_EQ(a.camera.fov, b.camera.fov);
    EXPECT_EQ(a.camera.width, b.camera.width);
    EXPECT_EQ(a.camera.height, b.camera.height);
    EXPECT_EQ(a.medium.sigma_a, b.medium.sigma_a);
    EXPECT_EQ(a.medium.sigma_s, b.medium.sigma_s);
    EXPECT_EQ(a.medium.g, b.medium.g);
    EXPECT_EQ(a.medium.density_scale, b.medium.density_scale);
    ASSERT_EQ(a.lights.size(), b.lights.size());
    for (size_t i = 0; i < a.lights.size(); ++i) {
        ASSERT_EQ(a.lights[i].index(), b.lights[i].index()) << "light " << i;
        std::visit(
            [&](const auto& la) {
                const auto& lb = std::get<std::decay_t<decltype(la)>>(b.lights[i]);
                for (const auto& param : la.params()) EXPECT_EQ(la.*param.member, lb.*param.member) << param.key;
            },
            a.lights[i]);
    }
    EXPECT_EQ(a.background, b.background);
    EXPECT_EQ(a.render.step, b.render.step);
    EXPECT_EQ(a.render.shadow_step, b.render.shadow_step);
    EXPECT_EQ(a.render.shadow_estimator, b.render.shadow_estimator);
    EXPECT_EQ(a.render.spp, b.render.spp);
    EXPECT_EQ(a.render.seed, b.render.seed);
    EXPECT_EQ(a.render.traversal, b.render.traversal);
    EXPECT_EQ(a.render.interpolation, b.render.interpolation);
    EXPECT_EQ(a.render.min_transmittance, b.render.min_transmittance);
}

TEST(SceneJson, ExampleParsesToExactValues) {
    const Scene s = parse(kExample);
    EXPECT_EQ(s.vdb, "/scenes/smoke.0042.vdb");
    EXPECT_EQ(s.grid, "density");
    EXPECT_EQ(s.camera.eye, Vec3(0.3, -0.2, 4.1));
    EXPECT_EQ(s.camera.lookat, Vec3(0.3, -0.2, 0.1));
    EXPECT_EQ(s.camera.up, Vec3(0, 1, 0));
    EXPECT_EQ(s.camera.fov, 40);
    EXPECT_EQ(s.camera.width, 640);
    EXPECT_EQ(s.camera.height, 360);
    EXPECT_EQ(s.medium.sigma_a, Rgb(0.5));
    EXPECT_EQ(s.medium.sigma_s, Rgb(4, 5, 6));
    EXPECT_EQ(s.medium.g, 0.3);
    EXPECT_EQ(s.medium.density_scale, 1.0);
    ASSERT_EQ(s.lights.size(), 1u);
    const auto& l = std::get<DirectionalLightSpec>(s.lights[0]);
    EXPECT_EQ(l.dir, normalize(Vec3(0.577, 0.577, 0.577)));  // normalised, not as written
    EXPECT_NEAR(length(l.dir), 1.0, 1e-15);
    EXPECT_EQ(l.irradiance, Rgb(3));
    EXPECT_EQ(s.background, Rgb(0));
    EXPECT_EQ(s.render.step, 0.5);
    EXPECT_EQ(s.render.shadow_step, 1.0);
    EXPECT_EQ(s.render.shadow_estimator, ShadowEstimator::Exact);
    EXPECT_EQ(s.render.spp, 1);
    EXPECT_EQ(s.render.seed, 0u);
    EXPECT_EQ(s.render.traversal, Traversal::Auto);
    EXPECT_EQ(s.render.interpolation, Interpolation::Trilinear);
    EXPECT_EQ(s.render.min_transmittance, 1e-4);
}

TEST(SceneJson, NonDefaultValuesAreRead) {
    const Scene s = parse(R"({"render": {"traversal": "dda", "interpolation": "nearest", "seed": 4294967295,
                              "spp": 16, "shadow_estimator": "lattice"}, "medium": {"sigma_s": 2.5},
                              "background": 0.25})");
    EXPECT_EQ(s.render.traversal, Traversal::Dda);
    EXPECT_EQ(s.render.shadow_estimator, ShadowEstimator::Lattice);
    EXPECT_EQ(s.render.interpolation, Interpolation::Nearest);
    EXPECT_EQ(s.render.seed, 4294967295u);
    EXPECT_EQ(s.render.spp, 16);
    EXPECT_EQ(s.medium.sigma_s, Rgb(2.5));  // one number means all three channels
    EXPECT_EQ(s.background, Rgb(0.25));
    EXPECT_EQ(parse(R"({"camera": {"width": 1e3}})").camera.width, 1000);  // integral float
}

TEST(SceneJson, MissingFieldsKeepDefaults) {
    expectSameScene(parse("{}"), Scene{});
    EXPECT_TRUE(parse("{}").vdb.empty());  // the positional input may supply it

    Scene expected;
    expected.camera.fov = 30;
    expected.medium.g = -0.5;
    expectSameScene(parse(R"({"camera": {"fov": 30}, "medium": {"g": -0.5}})"), expected);
}

TEST(SceneJson, LightsReplaceTheDefaultListAndKeepPerLightDefaults) {
    const Scene s = parse(R"({"lights": [{"irradiance": 2}, {"dir": [0, 0, -5]}]})");
    ASSERT_EQ(s.lights.size(), 2u);
    const auto& a = std::get<DirectionalLightSpec>(s.lights[0]);
    const auto& b = std::get<DirectionalLightSpec>(s.lights[1]);
    EXPECT_EQ(a.dir, defaultLightDir());
    EXPECT_EQ(a.irradiance, Rgb(2));
    EXPECT_EQ(b.dir, Vec3(0, 0, -1));
    EXPECT_EQ(b.irradiance, Rgb(3));
    EXPECT_TRUE(parse(R"({"lights": []})").lights.empty());  // allowed: see readLights
}

TEST(SceneJson, UnknownFieldsNameThePathAndSuggest) {
    EXPECT_EQ(parseError(R"({"medium": {"sigma_x": 1}})"),
              "scene.json: unknown field 'medium.sigma_x' (did you mean 'sigma_s'?)");
    EXPECT_EQ(parseError(R"({"camra": {}})"), "scene.json: unknown field 'camra' (did you mean 'camera'?)");
    EXPECT_EQ(parseError(R"({"lights": [{"dirr": [0, 1, 0]}]})"),
              "scene.json: unknown field 'lights[0].dirr' (did you mean 'dir'?)");
    EXPECT_EQ(parseError(R"({"render": {"shadowstep": 1}})"),
              "scene.json: unknown field 'render.shadowstep' (did you mean 'shadow_step'?)");
    EXPECT_EQ(parseError(R"({"camera": {"FOV": 1}})"),
              "scene.json: unknown field 'camera.FOV' (did you mean 'fov'?)");
}

struct BadCase {
    const char* json;
    const char* message;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.json; }

class SceneJsonRejects : public testing::TestWithParam<BadCase> {};

TEST_P(SceneJsonRejects, WithMessageNamingFieldAndValue) {
    EXPECT_EQ(parseError(GetParam().json), std::string("scene.json: ") + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(Ranges, SceneJsonRejects, testing::Values(
    BadCase{R"({"medium": {"g": 1.5}})", "medium.g = 1.5 is out of range (-1, 1)"},
    BadCase{R"({"medium": {"g": -1}})", "medium.g = -1 is out of range (-1, 1)"},
    BadCase{R"({"medium": {"g": 1}})", "medium.g = 1 is out of range (-1, 1)"},
    BadCase{R"({"medium": {"sigma_a": -1}})", "medium.sigma_a = [-1, -1, -1] is out of range [0, inf)"},
    BadCase{R"({"medium": {"sigma_s": [1, -0.5, 1]}})", "medium.sigma_s = [1, -0.5, 1] is out of range [0, inf)"},
    BadCase{R"({"medium": {"density_scale": -2}})", "medium.density_scale = -2 is out of range [0, inf)"},
    BadCase{R"({"background": [0, 0, -1]})", "background = [0, 0, -1] is out of range [0, inf)"},
    BadCase{R"({"lights": [{"irradiance": [1, -1, 1]}]})",
            "lights[0].irradiance = [1, -1, 1] is out of range [0, inf)"},
    BadCase{R"({"lights": [{}, {"dir": [0, 0, 0]}]})", "lights[1].dir = [0, 0, 0] must be non-zero and finite"},
    BadCase{R"({"lights": [{"type": "point"}]})", "lights[0] = {\"type\":\"point\"} is a point light without 'position'"},
    BadCase{R"({"lights": [{"type": "spot"}]})", "lights[0].type 'spot' is not a light type: directional or point"},
    BadCase{R"({"camera": {"fov": 0}})", "camera.fov = 0 is out of range (0, 180)"},
    BadCase{R"({"camera": {"fov": 180}})", "camera.fov = 180 is out of range (0, 180)"},
    BadCase{R"({"camera": {"width": 0}})", "camera.width = 0 is out of range [1, 65536]"},
    BadCase{R"({"camera": {"height": 65537}})", "camera.height = 65537 is out of range [1, 65536]"},
    BadCase{R"({"camera": {"width": 1e10}})", "camera.width = 10000000000.0 is out of range [1, 65536]"},
    BadCase{R"({"camera": {"up": [0, 0, 0]}})", "camera.up = [0, 0, 0] must be non-zero and finite"},
    BadCase{R"({"camera": {"up": [0, 0, 2], "eye": [0, 0, 3], "lookat": [0, 0, 0]}})",
            "camera.up = [0, 0, 2] is parallel to the view direction [0, 0, -1]"},
    BadCase{R"({"camera": {"eye": [1, 2, 3], "lookat": [1, 2, 3]}})",
            "camera.eye = [1, 2, 3] equals the lookat point, so the camera has no view direction"},
    BadCase{R"({"camera": {"eye": [1, 0, 0], "lookat": [3, 0, 0], "up": [-1, 0, 0]}})",
            "camera.up = [-1, 0, 0] is parallel to the view direction [1, 0, 0]"},
    BadCase{R"({"render": {"step": 0}})", "render.step = 0 is out of range (0, inf)"},
    BadCase{R"({"render": {"shadow_step": -1}})", "render.shadow_step = -1 is out of range (0, inf)"},
    BadCase{R"({"render": {"min_transmittance": -1e-9}})",
            "render.min_transmittance = -1e-09 is out of range [0, 1)"},
    BadCase{R"({"render": {"min_transmittance": 1}})", "render.min_transmittance = 1 is out of range [0, 1)"},
    BadCase{R"({"camera": {"fov": 1e-300}})", "camera.fov = 1e-300 is below the smallest field of view, 1e-06 degrees"},
    BadCase{R"({"camera": {"eye": [0, 0, 1e300]}})",
            "camera.eye = [0, 0, 1e+300] is too far out: coordinates must be within +-1e+150 world units"},
    BadCase{R"({"camera": {"lookat": [-1e151, 0, 0]}})",
            "camera.lookat = [-1e+151, 0, 0] is too far out: coordinates must be within +-1e+150 world units"},
    BadCase{R"({"vdb": "a.vdb\u0000.txt"})", "vdb = \"/scenes/a.vdb?.txt\" contains a NUL character"},
    BadCase{R"({"grid": "density\u0000"})", "grid = \"density?\" contains a NUL character"},
    BadCase{R"({"render": {"spp": 0}})", "render.spp = 0 is out of range [1, 1048576]"},
    BadCase{R"({"render": {"spp": 1048577}})", "render.spp = 1048577 is out of range [1, 1048576]"},
    BadCase{R"({"render": {"seed": -1}})", "render.seed = -1 is out of range [0, 4294967296)"},
    BadCase{R"({"render": {"seed": 4294967296}})", "render.seed = 4294967296 is out of range [0, 4294967296)"},
    BadCase{R"({"render": {"traversal": "HDD"}})",
            "render.traversal 'HDD' is not one of: auto, hdda, dda (did you mean 'hdda'?)"},
    BadCase{R"({"render": {"interpolation": "cubic"}})",
            "render.interpolation 'cubic' is not one of: trilinear, nearest (did you mean 'nearest'?)"}));

INSTANTIATE_TEST_SUITE_P(Types, SceneJsonRejects, testing::Values(
    BadCase{R"({"render": {"spp": 1.5}})", "render.spp = 1.5 must be an integer"},
    BadCase{R"({"render": {"seed": "7"}})", "render.seed = \"7\" must be an integer"},
    BadCase{R"({"render": {"step": true}})", "render.step = true must be a number"},
    BadCase{R"({"render": {"traversal": 1}})", "render.traversal = 1 must be a string"},
    BadCase{R"({"render": {"shadow_estimator": "exakt"}})",
            "render.shadow_estimator 'exakt' is not one of: exact, lattice (did you mean 'exact'?)"},
    BadCase{R"({"camera": {"fov": "wide"}})", "camera.fov = \"wide\" must be a number"},
    BadCase{R"({"camera": {"eye": [1, 2]}})", "camera.eye = [1,2] must be an array of 3 numbers"},
    BadCase{R"({"camera": {"lookat": [1, 2, "3"]}})", "camera.lookat = [1,2,\"3\"] must be an array of 3 numbers"},
    BadCase{R"({"camera": {"eye": null}})", "camera.eye = null must be an array of 3 numbers"},
    BadCase{R"({"camera": 5})", "camera = 5 must be an object"},
    BadCase{R"({"medium": {"sigma_a": "red"}})", "medium.sigma_a = \"red\" must be a number or an array of 3 numbers"},
    BadCase{R"({"medium": {"sigma_s": [1, 2, 3, 4]}})", "medium.sigma_s = [1,2,3,4] must be an array of 3 numbers"},
    BadCase{R"({"lights": {"dir": [0, 1, 0]}})", "lights = {\"dir\":[0,1,0]} must be an array of lights"},
    BadCase{R"({"lights": [3]})", "lights[0] = 3 must be an object"},
    BadCase{R"({"vdb": 3})", "vdb = 3 must be a string"},
    BadCase{R"({"vdb": ""})", "vdb = \"\" is empty; leave the field out for its default"},
    BadCase{R"({"grid": ["density"]})", "grid = [\"density\"] must be a string"},
    BadCase{"[1, 2]", "a scene must be a JSON object, not [1,2]"},
    BadCase{R"({"medium": {"g": 0.1}, "medium": {"g": 0.2}})", "duplicate field 'medium'"},
    BadCase{R"({"medium": {"g": 1e400}})", "invalid JSON: number overflow parsing '1e400'"}));

TEST(SceneJson, InvalidJsonIsOneLineWithSourceLineAndColumn) {
    const std::string m = parseError("{\n  \"fov\" 40\n}");
    EXPECT_EQ(m.rfind("scene.json: invalid JSON at line 2, column ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    const std::string empty = parseError("");
    EXPECT_EQ(empty.rfind("scene.json: invalid JSON at line 1, column 1", 0), 0u) << empty;
    const std::string control = parseError("{\"a\n\": 1}");  // a raw newline inside a string
    EXPECT_EQ(control.find('\n'), std::string::npos) << control;
    EXPECT_NE(control.find("scene.json: invalid JSON"), std::string::npos) << control;
}

TEST(SceneJson, RelativeVdbResolvesAgainstSceneFolder) {
    EXPECT_EQ(parse(R"({"vdb": "smoke.vdb"})", "/data/shot").vdb, "/data/shot/smoke.vdb");
    EXPECT_EQ(parse(R"({"vdb": "./caches/smoke.vdb"})", "/data/shot").vdb, "/data/shot/caches/smoke.vdb");
    EXPECT_EQ(parse(R"({"vdb": "../smoke.vdb"})", "/data/shot").vdb, "/data/shot/../smoke.vdb");
    EXPECT_EQ(parse(R"({"vdb": "/abs/smoke.vdb"})", "/data/shot").vdb, "/abs/smoke.vdb");
    EXPECT_EQ(parse(R"({"vdb": "smoke.vdb"})", "").vdb, "smoke.vdb");
}

class SceneFile : public testing::Test {
protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() /
               ("vdbmarch_scene_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    std::string write(const std::string& name, const std::string& text) {
        std::ofstream(mDir / name) << text;
        return (mDir / name).string();
    }
    fs::path mDir;
};

TEST_F(SceneFile, LoadsAndResolvesAgainstItsFolder) {
    const std::string path = write("shot.json", R"({"vdb": "smoke.vdb", "medium": {"g": 0.5}})");
    const Scene s = loadSceneFile(path);
    EXPECT_EQ(s.vdb, (mDir / "smoke.vdb").string());
    EXPECT_TRUE(fs::path(s.vdb).is_absolute());
    EXPECT_EQ(s.medium.g, 0.5);
}

TEST_F(SceneFile, ErrorsNameTheFile) {
    const std::string bad = write("bad.json", R"({"medium": {"g": 2}})");
    EXPECT_EQ(usageMessage([&] { loadSceneFile(bad); }), bad + ": medium.g = 2 is out of range (-1, 1)");
    const std::string missing = (mDir / "missing.json").string();
    const std::string m = usageMessage([&] { loadSceneFile(missing); });
    EXPECT_EQ(m.rfind("cannot read scene file '" + missing + "'", 0), 0u) << m;
    EXPECT_NE(usageMessage([&] { loadSceneFile(mDir.string()); }).find("is a directory"), std::string::npos);
}

Scene unusualScene() {
    Scene s;
    s.vdb = "/data/caches/smoke.0042.vdb";
    s.grid = "density[1]";
    s.camera.eye = Vec3(0.1, -1.0 / 3.0, 4.1);
    s.camera.lookat = Vec3(1e-17, 2.5e8, -0.0);
    s.camera.up = Vec3(0.2, 0.9, 0.1);
    s.camera.fov = 33.3;
    s.camera.width = 1920;
    s.camera.height = 7;
    s.medium.sigma_a = Rgb(0.1, 0.2, 0.3);
    s.medium.sigma_s = Rgb(1.0 / 7.0, 5, 6e-5);
    s.medium.g = -0.77;
    s.medium.density_scale = 2.125;
    s.lights = {DirectionalLightSpec{}, DirectionalLightSpec{normalize(Vec3(-1, 2, -3)), Rgb(0.5, 7, 1e-3)},
                PointLightSpec{Vec3(-0.1, 1e-9, 3e5), Rgb(0, 1.0 / 3.0, 12)}};
    s.background = Rgb(0.01, 0.02, 0.03);
    s.render.step = 0.3;
    s.render.shadow_step = 2.7;
    s.render.shadow_estimator = ShadowEstimator::Lattice;
    s.render.spp = 12;
    s.render.seed = 4294967295u;
    s.render.traversal = Traversal::Hdda;
    s.render.interpolation = Interpolation::Nearest;
    s.render.min_transmittance = 0;
    return s;
}

TEST(SceneJson, RoundTripIsIdentical) {
    const Scene s = unusualScene();
    expectSameScene(sceneFromJson(sceneToJson(s), "/elsewhere", "exr"), s);
    expectSameScene(sceneFromJson(sceneToJson(Scene{}), "", "exr"), Scene{});
    const Scene example = parse(kExample);  // normalised light dirs survive re-normalising
    expectSameScene(parse(sceneToJson(example)), example);
    Scene dark;
    dark.lights.clear();
    expectSameScene(parse(sceneToJson(dark)), dark);
}

TEST(SceneJson, ToJsonPutsOneValuePerLineForDiffs) {
    const std::string text = sceneToJson(Scene{});
    EXPECT_NE(text.find("\n    \"up\": [0.0, 1.0, 0.0],\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\n    \"fov\": 40.0,\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\n    { \"type\": \"directional\", \"dir\": ["), std::string::npos) << text;
}

TEST(SceneJson, ToJsonWritesEveryFieldAsScenemdSpellsIt) {
    const nlohmann::json j = nlohmann::json::parse(sceneToJson(unusualScene()));
    EXPECT_EQ(j["render"]["traversal"], "hdda");
    EXPECT_EQ(j["render"]["interpolation"], "nearest");
    EXPECT_TRUE(j["render"]["seed"].is_number_unsigned());
    EXPECT_TRUE(j["render"]["spp"].is_number_integer());
    EXPECT_EQ(j["medium"]["sigma_s"].size(), 3u);  // RGB always as 3-arrays
    ASSERT_EQ(j["lights"].size(), 3u);
    EXPECT_EQ(j["lights"][2]["type"], "point");
    EXPECT_EQ(j["lights"][2].size(), 3u);  // type, position, intensity: no directional field
    EXPECT_EQ(j["camera"].size(), 6u);
    EXPECT_EQ(j.size(), 7u);

    const nlohmann::json d = nlohmann::json::parse(sceneToJson(Scene{}));
    EXPECT_FALSE(d["camera"].contains("eye"));  // unset: the camera frames the medium
    EXPECT_FALSE(d["camera"].contains("lookat"));
    EXPECT_FALSE(d.contains("vdb"));
    EXPECT_TRUE(d["background"].is_array());
}

TEST(ValidateScene, DefaultsAndExamplePass) {
    EXPECT_NO_THROW(validateScene(Scene{}));
    EXPECT_NO_THROW(validateScene(unusualScene()));
}

TEST(ValidateScene, MessagesNameTheFlagAndValue) {
    auto message = [](auto edit) {
        Scene s;
        edit(s);
        return usageMessage([&] { validateScene(s); });
    };
    EXPECT_EQ(message([](Scene& s) { s.medium.g = 1.5; }), "--g 1.5 is out of range (-1, 1)");
    EXPECT_EQ(message([](Scene& s) { s.camera.fov = std::nan(""); }), "--fov nan is out of range (0, 180)");
    EXPECT_EQ(message([](Scene& s) { s.medium.sigma_a = Rgb(1, -1, 1); }), "--sigma-a 1,-1,1 is out of range [0, inf)");
    EXPECT_EQ(message([](Scene& s) { s.background = Rgb(INFINITY); }),
              "--background inf,inf,inf is out of range [0, inf)");
    EXPECT_EQ(message([](Scene& s) { s.render.spp = 0; }), "--spp 0 is out of range [1, 1048576]");
    EXPECT_EQ(message([](Scene& s) { s.camera.height = -3; }), "--res height -3 is out of range [1, 65536]");
    EXPECT_EQ(message([](Scene& s) { s.render.min_transmittance = -1; }),
              "--min-transmittance -1 is out of range [0, 1)");
    EXPECT_EQ(message([](Scene& s) { s.grid = std::string(2000, 'g'); }),
              "--grid \"" + std::string(40, 'g') + "...\" is 2000 bytes long, over the limit of 1024");
    EXPECT_EQ(message([](Scene& s) { s.lights.resize(1025); }), "1025 lights are over the limit of 1024");
    EXPECT_EQ(message([](Scene& s) { s.lights.push_back(DirectionalLightSpec{Vec3(0), Rgb(1)}); }),
              "--light #2 direction 0,0,0 must be non-zero and finite");
    EXPECT_EQ(message([](Scene& s) { s.camera.eye = s.camera.lookat = Vec3(1, 2, 3); }),
              "--eye 1,2,3 equals the lookat point, so the camera has no view direction");
    EXPECT_EQ(message([](Scene& s) { s.camera.eye = Vec3(0, 5, 0), s.camera.lookat = Vec3(0); }),
              "--up 0,1,0 is parallel to the view direction 0,-1,0");
    EXPECT_EQ(message([](Scene& s) { s.camera.up = Vec3(0, 0, -1), s.camera.eye = Vec3(0, 0, 5), s.camera.lookat = Vec3(0); }),
              "--up 0,0,-1 is parallel to the view direction 0,0,-1");
    // A Z-up `up` alone is fine: the default view is then from −y (model.md §4 rev 3).
    EXPECT_EQ(message([](Scene& s) { s.camera.up = Vec3(0, 0, -1); }), "<no error>");
    // With only lookat given the default eye is c + D·z, so the view depends on the medium:
    // left to the camera once it is loaded (Camera_test).
    EXPECT_EQ(message([](Scene& s) { s.camera.lookat = Vec3(4), s.camera.up = Vec3(0, 0, -1); }), "<no error>");
}

TEST(SceneJson, DeepNestingIsRefusedWithoutOverflowingTheStack) {
    // 100,000 '[' in a field that fails its type check: the message's dump() used to recurse
    // through all of them.
    const std::string deep(100000, '[');
    for (const std::string& text : {"{\"medium\": {\"g\": " + deep + std::string(100000, ']') + "}}",
                                    "{\"grid\": " + deep, deep}) {
        const std::string m = usageMessage([&] { parse(text); });
        EXPECT_EQ(m, "scene.json: invalid JSON: nested deeper than 16 levels") << m.substr(0, 200);
    }
    EXPECT_NO_THROW(parse(R"({"lights": [{"dir": [0, 1, 0]}]})"));  // scene.md's own depth
}

TEST(SceneJson, LongValuesAreShortenedInMessages) {
    const std::string m = usageMessage([&] { parse("{\"" + std::string(100000, 'k') + "\": 1}"); });
    EXPECT_LT(m.size(), 400u) << m.substr(0, 400);
    EXPECT_NE(m.find("unknown field"), std::string::npos) << m.substr(0, 400);
}

TEST(LoadSceneFile, OnlyBoundedRegularFilesAreRead) {
    const fs::path dir = fs::temp_directory_path() / ("vdbmarch-scenefile-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string fifo = (dir / "scene.fifo").string();
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // A FIFO without a writer used to block forever in open(); /dev/zero was read whole.
    EXPECT_NE(usageMessage([&] { loadSceneFile(fifo); }).find("is a FIFO or pipe, not a regular file"),
              std::string::npos);
    EXPECT_NE(usageMessage([] { loadSceneFile("/dev/zero"); }).find("is a character device, not a regular file"),
              std::string::npos);
    const std::string big = (dir / "big.json").string();
    std::ofstream(big) << std::string(kMaxSceneFileBytes + 1, ' ');
    EXPECT_EQ(usageMessage([&] { loadSceneFile(big); }),
              "scene file '" + big + "' is 1048577 bytes, over the limit of 1048576 bytes");
    const std::string ok = (dir / "ok.json").string();
    std::ofstream(ok) << std::string(kMaxSceneFileBytes - 2, ' ') << "{}";
    EXPECT_NO_THROW(loadSceneFile(ok));
    EXPECT_NE(usageMessage([&] { loadSceneFile(dir.string()); }).find("is a directory"), std::string::npos);
    fs::remove_all(dir);
}

TEST(ValidateScene, ViewChecksNeedAKnownViewDirection) {
    Scene s;
    s.camera.up = Vec3(0, 0, 1);
    s.camera.eye = Vec3(0, 0, 5);  // lookat defaults to the medium's centre: unknown here
    EXPECT_NO_THROW(validateScene(s));
    s.camera.up = Vec3(1e-3, 0, 1);  // nearly, but not exactly, parallel is a valid camera
    s.camera.lookat = Vec3(0);
    EXPECT_NO_THROW(validateScene(s));
}

TEST(SceneEnums, ParseAndPrint) {
    for (Traversal t : {Traversal::Auto, Traversal::Hdda, Traversal::Dda})
        EXPECT_EQ(parseTraversal(toString(t), "--traversal"), t);
    for (Interpolation i : {Interpolation::Trilinear, Interpolation::Nearest})
        EXPECT_EQ(parseInterpolation(toString(i), "--interpolation"), i);
    EXPECT_STREQ(toString(Traversal::Hdda), "hdda");
    EXPECT_STREQ(toString(Interpolation::Nearest), "nearest");
    EXPECT_EQ(usageMessage([] { parseTraversal("HDDA", "--traversal"); }),
              "--traversal 'HDDA' is not one of: auto, hdda, dda (did you mean 'hdda'?)");
    EXPECT_EQ(usageMessage([] { parseInterpolation("", "--interpolation"); }).rfind("--interpolation '' is", 0), 0u);
}

}  // namespace
