/// @file SceneSeeds_test.cpp
/// The scene fuzzer's seed corpus (tests/fuzz/corpus/scene) under the fuzz target's own
/// contract, in every build: each seed parses (and survives its round trip) or is one
/// Usage error on one line. The seeds added for issue #23 must be refused, naming the
/// field at fault.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch {
namespace {

std::string seedText(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// "" when the seed parses and round-trips, else the one-line Usage message.
std::string verdict(const std::string& text) {
    try {
        const Scene s = sceneFromJson(text, "/fuzz", "seed.json");
        (void)sceneFromJson(sceneToJson(s), "/fuzz", "roundtrip.json");
        return "";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage) << e.what();
        const std::string m = e.what();
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
        EXPECT_FALSE(m.empty());
        return m.empty() ? "(empty message)" : m;
    }
}

TEST(SceneSeeds, EverySeedMeetsTheFuzzTargetsContract) {
    const std::filesystem::path dir = std::filesystem::path(VDBMARCH_SOURCE_DIR) / "tests/fuzz/corpus/scene";
    int seeds = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        ++seeds;
        (void)verdict(seedText(e.path()));
    }
    EXPECT_GE(seeds, 8);
}

TEST(SceneSeeds, TheIssue23SeedsAreRefusedNamingTheField) {
    const std::filesystem::path dir = std::filesystem::path(VDBMARCH_SOURCE_DIR) / "tests/fuzz/corpus/scene";
    const std::string types = verdict(seedText(dir / "light-types.json"));
    EXPECT_NE(types.find("lights[0].type 'Point' is not a light type"), std::string::npos) << types;
    EXPECT_NE(types.find("did you mean 'point'"), std::string::npos) << types;
    const std::string empty = verdict(seedText(dir / "empty-strings.json"));
    EXPECT_NE(empty.find("is empty"), std::string::npos) << empty;
}

}  // namespace
}  // namespace vdbmarch
