/// @file Recipes_test.cpp
/// Every malformed file of ../shared/fuzz/recipes.json (the fuzzing campaign's worst
/// finds: heap overflows, null leaves, runaway counts and lengths, file version 0, a
/// huge map scale, a stray library warning), rebuilt here byte for byte, including the
/// two "shuffled blocks" recipes the file describes in words. Each must end, for both
/// `info` and a small render, as exit 3 with one line naming the file, within 10 s and
/// 1 GiB, leaving nothing in the output folder. Recipes the pre-read (VdbLayout.cpp) is
/// meant to catch must be refused by it, not by the isolated reader's crash net.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz/FuzzTestSupport.h"
#include "support/SharedData.h"

namespace {

using namespace vdbmarch::test;
namespace fs = std::filesystem;

const std::string kFuzzDir = std::string(VDBMARCH_SHARED_VDB_DIR) + "/../../fuzz";

struct Recipe {
    std::string name, source, what;
    std::string bytes;  ///< the malformed file
};

std::vector<int> numbers(const std::string& s) {
    std::vector<int> v;
    const std::regex num("-?[0-9]+");
    for (auto it = std::sregex_iterator(s.begin(), s.end(), num); it != std::sregex_iterator(); ++it)
        v.push_back(std::stoi(it->str()));
    return v;
}

std::string fromHex(const std::string& hex) {
    std::string out;
    for (std::size_t i = 0; i + 1 < hex.size(); i += 2) out.push_back(char(std::stoi(hex.substr(i, 2), nullptr, 16)));
    return out;
}

/// recipes.json, applied like apply.py; the shuffled-blocks recipes from their words:
/// "shuffle buffer region [a,b) cut at [c1..c6] permutation [p0..p6]" puts piece p_i i-th.
std::vector<Recipe> loadRecipes() {
    std::vector<Recipe> out;
    std::ifstream in(kFuzzDir + "/recipes.json");
    if (!in) return out;
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& r : j) {
        Recipe x;
        x.name = r.at("name");
        x.source = r.at("source");
        x.what = r.value("what", "");
        std::string b = readFile(sharedVdb(x.source));
        if (r.contains("patch")) {
            for (const auto& p : r["patch"]) {
                const std::size_t at = p[0].get<std::size_t>();
                const std::string v = fromHex(p[1].get<std::string>());
                b.replace(at, v.size(), v);
            }
        } else if (r.contains("insert")) {
            b.insert(r["insert"][0].get<std::size_t>(), fromHex(r["insert"][1].get<std::string>()));
        } else if (x.what.find("shuffle buffer region") != std::string::npos) {
            const std::vector<int> n = numbers(x.what);  // a, b, 6 cuts, 7 indices
            if (n.size() != 15) throw std::runtime_error("unexpected shuffle recipe: " + x.what);
            std::vector<int> cuts{n[0]};
            cuts.insert(cuts.end(), n.begin() + 2, n.begin() + 8);
            cuts.push_back(n[1]);
            std::vector<std::string> pieces;
            for (std::size_t i = 0; i + 1 < cuts.size(); ++i) pieces.push_back(b.substr(cuts[i], cuts[i + 1] - cuts[i]));
            std::string region;
            for (int k = 8; k < 15; ++k) region += pieces.at(std::size_t(n[k]));
            b.replace(std::size_t(n[0]), region.size(), region);
        } else {
            continue;
        }
        x.bytes = std::move(b);
        out.push_back(std::move(x));
    }
    return out;
}

class Recipes : public ::testing::Test {
protected:
    void SetUp() override {
        if (!fs::is_directory(VDBMARCH_SHARED_VDB_DIR) || !fs::exists(kFuzzDir + "/recipes.json"))
            VDBMARCH_SKIP_WITHOUT_SHARED() << "shared fuzz recipes not found: " << kFuzzDir;
    }
};

TEST_F(Recipes, EveryRecipeEndsAsExit3WithOneLineFastAndSmall) {
    const std::vector<Recipe> recipes = loadRecipes();
    ASSERT_GE(recipes.size(), 23u) << "recipes.json should hold 21 byte recipes and 2 shuffles";
    for (const Recipe& r : recipes) {
        SCOPED_TRACE(r.name + ": " + r.what);
        CliScratch dir;
        const std::string path = dir.file(r.name + ".vdb");
        writeFile(path, r.bytes);
        const std::vector<std::vector<std::string>> commands = {
            {"info", path}, {"info", "--json", path}, {"render", path, "-o", dir.file("out.exr"), "--res", "24x16"}};
        for (const auto& args : commands) {
            SCOPED_TRACE(args[0] + (args.size() > 1 && args[1] == "--json" ? " --json" : ""));
            const HostileRun run = runHostile(args, 30);
            ASSERT_TRUE(endsCleanly(run));
            EXPECT_EQ(run.code, 3);
            EXPECT_TRUE(contains(run.err, path)) << run.err;
            EXPECT_LT(run.seconds, 10.0);
            EXPECT_LT(run.maxRssKiB, 1L << 20) << "peak memory over 1 GiB";
            // Not one of these needs OpenVDB's reader to fail first: the pre-read refuses them.
            EXPECT_FALSE(contains(run.err, "OpenVDB's reader")) << run.err;
        }
        EXPECT_TRUE(leftNothingIn(dir.path()));
        std::size_t entries = 0;
        for (const auto& e : fs::directory_iterator(dir.path())) entries += e.path().filename() != r.name + ".vdb";
        EXPECT_EQ(entries, 0u) << "files left in the output folder";
    }
}

}  // namespace
