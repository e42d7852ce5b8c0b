/// @file MalformedScenes_test.cpp
/// Hundreds of generated (seeded) malformed scene files: bad JSON, wrong types, huge and
/// tiny numbers, absurd sizes, unknown fields. Every one goes through the whole render
/// pipeline in-process (runRender, so that post-load caps count too) and must be a usage
/// error on one short line, fast; a sample also runs through the real binary under a
/// 1 GiB address-space limit: exit 2, one line, no crash, no large allocation.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"
#include "vdbmarch/pipeline/commands/RenderCommand.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace {

using namespace vdbmarch;
using json = nlohmann::json;

struct Malformed {
    std::string name;
    std::string text;
};

/// A valid, tiny scene: the generator breaks one thing at a time. It uses the `lattice`
/// shadow estimator so that an absurd shadow_step is in play (`exact` ignores it).
json base(const std::string& vdb) {
    return {{"vdb", vdb}, {"camera", {{"width", 16}, {"height", 12}}}, {"render", {{"shadow_estimator", "lattice"}}}};
}

json with(json j, const std::vector<std::string>& path, const json& value) {
    json* p = &j;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) p = &(*p)[path[i]];
    (*p)[path.back()] = value;
    return j;
}

std::string joined(const std::vector<std::string>& path) {
    std::string s;
    for (const auto& p : path) s += (s.empty() ? "" : ".") + p;
    return s;
}

std::vector<Malformed> generate(const std::string& vdb) {
    std::mt19937 rng(7);  // fixed seed: the same files every run
    std::vector<Malformed> out;
    const auto add = [&](const std::string& kind, const std::string& text) {
        out.push_back({kind + "-" + std::to_string(out.size()) + ".json", text});
    };
    const auto addJson = [&](const std::string& kind, const json& j) { add(kind, j.dump()); };

    // ---- wrong types, field by field
    const json str[] = {1, true, nullptr, json::array(), json::object(), json::array({"a"})};
    const json num[] = {"1", true, nullptr, json::array({1}), json::object()};
    const json integer[] = {"16", 1.5, true, nullptr, json::array({16})};
    const json vec3[] = {1, json::array({1, 2}), json::array({1, 2, 3, 4}), json::array({"1", 2, 3}),
                         json::array({json::array({1}), 2, 3}), json::object(), nullptr};
    const json rgb[] = {json::array({1, 2}), "red", true, nullptr, json::object(), json::array({1, json::array({2}), 3})};
    const json object[] = {1, "x", json::array(), nullptr, true};
    struct Field {
        std::vector<std::string> path;
        const json* bad;
        std::size_t count;
    };
    const Field fields[] = {
        {{"vdb"}, str, 6}, {{"grid"}, str, 6}, {{"camera"}, object, 5}, {{"camera", "eye"}, vec3, 7},
        {{"camera", "lookat"}, vec3, 7}, {{"camera", "up"}, vec3, 7}, {{"camera", "fov"}, num, 5},
        {{"camera", "width"}, integer, 5}, {{"camera", "height"}, integer, 5}, {{"medium"}, object, 5},
        {{"medium", "sigma_a"}, rgb, 6}, {{"medium", "sigma_s"}, rgb, 6}, {{"medium", "g"}, num, 5},
        {{"medium", "density_scale"}, num, 5}, {{"background"}, rgb, 6}, {{"render"}, object, 5},
        {{"render", "step"}, num, 5}, {{"render", "shadow_step"}, num, 5}, {{"render", "spp"}, integer, 5},
        {{"render", "seed"}, integer, 5}, {{"render", "traversal"}, str, 6},
        {{"render", "interpolation"}, str, 6}, {{"render", "min_transmittance"}, num, 5},
        {{"render", "light_cache"}, str, 6}};
    for (const Field& f : fields)
        for (std::size_t i = 0; i < f.count; ++i)
            if (!(f.path.back() == "light_cache" && f.bad[i].is_boolean()))  // true / false: on / off
                addJson("type-" + joined(f.path), with(base(vdb), f.path, f.bad[i]));
    for (const char* lights : {"{}", "1", "\"sun\"", "[1]", "[[]]", "[{\"dir\": 1}]", "[{\"type\": 3}]",
                               "[{\"irradiance\": \"x\"}]", "[{\"dir\": [0, 0, 0]}]", "[{\"type\": \"point\"}]",
                               "[{\"bogus\": 1}]", "[{\"irradiance\": -1}]", "[{\"dir\": [1, 2]}]"})
        addJson("lights", with(base(vdb), {"lights"}, json::parse(lights)));
    // Issue #23: a type in the wrong case or one we lack is named as the type, not as its
    // fields; an empty string is never "the default"; a point light too bright for float.
    for (const char* lights : {R"([{"type": "Point", "position": [0, 0, 0], "intensity": 1}])",
                               R"([{"type": "spot", "position": [0, 0, 0], "intensity": 1}])",
                               R"([{"type": ""}])",
                               R"([{"type": "point", "position": [0, 0, 0], "intensity": 1e300}])"})
        addJson("lights", with(base(vdb), {"lights"}, json::parse(lights)));
    for (const std::vector<std::string>& path :
         {std::vector<std::string>{"grid"}, {"vdb"}, {"medium", "emission_grid"}, {"medium", "color_grid"},
          {"medium", "levelset"}, {"render", "traversal"}, {"render", "light_cache"}})
        addJson("empty-" + joined(path), with(base(vdb), path, ""));

    // ---- out of range, huge and tiny numbers
    struct Range {
        std::vector<std::string> path;
        std::vector<json> values;
    };
    const Range ranges[] = {
        {{"camera", "fov"}, {0, 180, -5, 1e308, 1e-300, 1e-7, -1e-320}},
        {{"medium", "g"}, {1, -1, 1.5, -1e308}},
        {{"medium", "density_scale"}, {-1, -1e-300, 1e300, 1.7e308}},
        {{"render", "step"}, {0, -0.5, 1e-300, 1e-7, -1e308, 4.9e-324}},
        {{"render", "shadow_step"}, {0, -0.5, 1e-300, 1e-7}},
        {{"render", "min_transmittance"}, {1, 1.5, -1e-9, 1e308}},
        {{"camera", "width"}, {0, -1, 65537, 1e9, 1e308, 4294967297.0}},
        {{"camera", "height"}, {0, -7, 65537, 1e12}},
        {{"render", "spp"}, {0, -3, 1048577, 1e12, 1e308}},
        {{"render", "seed"}, {-1, 4294967296.0, 1e30, 0.5}},
        {{"camera", "eye"}, {json::array({0, 0, 1e300}), json::array({1e151, 0, 0})}},
        {{"camera", "lookat"}, {json::array({-1e200, 0, 0})}},
        {{"camera", "up"}, {json::array({0, 0, 0}), json::array({0, 0, -1e-300})}},
        {{"medium", "sigma_a"}, {-1, json::array({1, -1, 1}), -1e-300}},
        {{"background"}, {-1, 1e39, json::array({0, 1e308, 0})}},
    };
    for (const Range& r : ranges)
        for (const json& v : r.values) addJson("range-" + joined(r.path), with(base(vdb), r.path, v));
    json j = base(vdb);
    j["camera"]["eye"] = {1, 2, 3};
    j["camera"]["lookat"] = {1, 2, 3};
    addJson("eye-is-lookat", j);
    j = base(vdb);
    j["camera"]["eye"] = {0, 0, 5};
    j["camera"]["lookat"] = {0, 0, 0};
    j["camera"]["up"] = {0, 0, 1};
    addJson("up-along-the-view", j);
    j = base(vdb);
    j["medium"] = {{"sigma_a", 1e308}, {"sigma_s", 1e308}};
    addJson("sigma-t-overflow", j);
    addJson("irradiance", with(base(vdb), {"lights"}, json::parse(R"([{"irradiance": 1e308}])")));
    addJson("irradiance-g", with(with(base(vdb), {"lights"}, json::parse(R"([{"irradiance": 1e37}])")),
                                 {"medium", "g"}, 0.99));
    j = base(vdb);
    j["camera"]["width"] = 65536;
    j["camera"]["height"] = 65536;
    addJson("film-budget", j);
    j["camera"]["width"] = 4096;
    j["camera"]["height"] = 4096;
    j["render"] = {{"spp", 1048576}};
    addJson("camera-rays", j);

    // ---- absurd sizes
    std::string many = "[";
    for (int i = 0; i < 2000; ++i) many += std::string(i ? "," : "") + "{}";
    addJson("many-lights", with(base(vdb), {"lights"}, json::parse(many + "]")));
    addJson("long-grid", with(base(vdb), {"grid"}, std::string(100000, 'g')));
    addJson("long-vdb", with(base(vdb), {"vdb"}, std::string(5000, 'v') + ".vdb"));
    addJson("nul-vdb", with(base(vdb), {"vdb"}, vdb + std::string(1, '\0') + ".txt"));
    addJson("nul-grid", with(base(vdb), {"grid"}, std::string("density") + std::string(1, '\0')));
    addJson("long-background", with(base(vdb), {"background"}, json(std::vector<double>(100000, 1.0))));
    addJson("long-key", with(base(vdb), {std::string(10000, 'k')}, 1));
    add("over-1MiB", "{\"grid\": \"" + std::string((1 << 20) + 10, 'a') + "\"}");
    add("over-1MiB-spaces", std::string((1 << 20) + 1, ' ') + "{}");
    for (const std::string field : {"medium\": {\"g", "camera\": {\"eye", "lights", "grid"})
        for (const std::size_t depth : {17, 1000, 100000})
            add("deep", "{\"" + field + "\": " + std::string(depth, '[') + std::string(depth, ']') +
                            (field.find('{') != std::string::npos ? "}}" : "}"));
    add("deep-open", std::string(100000, '['));
    add("deep-objects", [] {
        std::string t;
        for (int i = 0; i < 50000; ++i) t += "{\"a\":";
        return t + "1" + std::string(50000, '}');
    }());

    // ---- unknown fields, seeded names
    const char* parents[] = {"", "camera", "medium", "render"};
    std::uniform_int_distribution<int> letter('a', 'z'), length(1, 12), parent(0, 3);
    for (int i = 0; i < 12; ++i) {
        std::string key;
        for (int n = length(rng); n > 0; --n) key += char(letter(rng));
        const std::string p = parents[parent(rng)];
        addJson("unknown", p.empty() ? with(base(vdb), {"x" + key}, 1) : with(base(vdb), {p, "x" + key}, 1));
    }
    addJson("unknown-light", with(base(vdb), {"lights"}, json::parse(R"([{"direction": [0, 1, 0]}])")));

    // ---- bad JSON
    for (const char* t : {"", " ", "{", "}", "[", "{\"vdb\":}", "{'vdb': 1}", "{\"a\" 1}", "{\"camera\": {},}",
                          "{\"render\": {\"step\": NaN}}", "{\"render\": {\"step\": Infinity}}",
                          "{\"render\": {\"step\": 1e400}}", "{\"render\": {\"spp\": 1e99999}}", "// c\n{}",
                          "{} {}", "{\"vdb\": \"a\" \"b\"}", "{\"vdb\": \"\\x\"}", "{\"vdb\": \"\\ud800\"}",
                          "\xef\xbb\xbf{", "{\"grid\": \"\xff\xfe\"}", "{\"grid\": \"\xc3\"}", "null", "42",
                          "\"scene\"", "[{}]", "true", "{\"camera\": {\"fov\": 40}, \"camera\": {}}",
                          "{\"medium\": {\"g\": 0.1, \"g\": 0.2}}", "{\"render\": {\"step\": 0x10}}",
                          "{\"render\": {\"step\": .5}}", "{\"render\": {\"step\": 05}}", "{\"render\": {\"step\": +1}}",
                          "{\"render\": {\"step\": 1.}}", "{\"vdb\": \"a\nb\"}"})
        add("syntax", t);
    const std::string valid = base(vdb).dump();
    std::uniform_int_distribution<std::size_t> cut(0, valid.size() - 1);
    for (int i = 0; i < 15; ++i) add("truncated", valid.substr(0, cut(rng)));
    std::uniform_int_distribution<int> byte(0, 255), size(1, 400);
    for (int i = 0; i < 12; ++i) {
        std::string t = "{";
        for (int n = size(rng); n > 0; --n) t += char(byte(rng));
        add("garbage", t);
    }
    return out;
}

/// One line, short, and (for errors found while reading the file) naming it.
::testing::AssertionResult goodMessage(const std::string& m) {
    if (m.find('\n') != std::string::npos || m.find('\r') != std::string::npos)
        return ::testing::AssertionFailure() << "more than one line: " << m.substr(0, 300);
    if (m.size() > 1000) return ::testing::AssertionFailure() << m.size() << " bytes: " << m.substr(0, 300);
    if (m.empty()) return ::testing::AssertionFailure() << "empty message";
    return ::testing::AssertionSuccess();
}

struct MalformedScenes : ::testing::Test {
    test::CliScratch dir;
    std::string vdb = dir.file("box.vdb");
    std::vector<Malformed> files;
    void SetUp() override {
        openvdb::initialize();
        openvdb::io::File f(vdb);
        f.write({test::makeBox(openvdb::Coord(0), openvdb::Coord(5), 1.0f)});
        f.close();
        files = generate(vdb);
        for (const Malformed& m : files) test::writeFile(dir.file(m.name), m.text);
    }
};

TEST_F(MalformedScenes, AllAreUsageErrorsThroughThePipeline) {
    ASSERT_GE(files.size(), 150u);
    RenderLog log;
    log.warning = [](const std::string&) {};
    int refused = 0;
    for (const Malformed& m : files) {
        SCOPED_TRACE(m.name);
        const auto start = std::chrono::steady_clock::now();
        std::string message = "<no error>";
        ErrorKind kind = ErrorKind::Other;
        try {
            RenderRequest request;
            request.scene = loadSceneFile(dir.file(m.name));
            request.output = dir.file("out.exr");
            runRender(std::move(request), log);
        } catch (const Error& e) {
            message = e.what();
            kind = e.kind();
        } catch (const std::exception& e) {
            message = std::string("<not a vdbmarch::Error> ") + e.what();
        }
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        EXPECT_EQ(kind, ErrorKind::Usage) << message.substr(0, 300);
        EXPECT_TRUE(goodMessage(message));
        EXPECT_LT(seconds, 2.0) << message.substr(0, 300);
        refused += kind == ErrorKind::Usage;
    }
    EXPECT_TRUE(test::leftNothingIn(dir.path()));
    RecordProperty("refused", refused);
}

TEST_F(MalformedScenes, ASampleThroughTheBinaryUnderAMemoryLimit) {
    // Every 10th file: the binary's start-up dominates, so all of them would take minutes.
    for (std::size_t i = 0; i < files.size(); i += 10) {
        const Malformed& m = files[i];
        SCOPED_TRACE(m.name);
        const test::CliRun r = test::runGuarded("render --scene " + test::q(dir.file(m.name)) + " -o " +
                                                    test::q(dir.file("out.exr")),
                                                20, 1048576);
        EXPECT_EQ(r.code, 2) << r.err.substr(0, 300);
        EXPECT_TRUE(test::isOneErrorLine(r.err));
        EXPECT_LT(r.errBytes, 1000u);
        EXPECT_TRUE(r.out.empty());
    }
    EXPECT_TRUE(test::leftNothingIn(dir.path()));
}

}  // namespace
