/// @file EmptyValues_test.cpp
/// One rule for empty values (issue #23 item 7, docs/cli.md): a flag or a positional given
/// as '' and a scene field given as "" are exit 2 naming it, never a silent default or
/// "none"; an environment variable set to "" counts as unset. Every flag that takes a
/// value is found in the subcommand's own --help, so a flag added later is covered.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

using test::CliRun;
using test::q;

/// The long names of the options of `subcommand --help` that take a value.
std::vector<std::string> valueFlags(const std::string& dir, const std::string& subcommand) {
    const CliRun help = test::runIn(dir, subcommand + " --help");
    EXPECT_EQ(help.code, 0) << help.err;
    std::vector<std::string> flags;
    std::istringstream lines(help.out);
    const std::regex option(R"(^  (?:-\w,)?(--[\w-]+) TEXT)");
    for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (std::regex_search(line, m, option)) flags.push_back(m[1]);
    }
    return flags;
}

::testing::AssertionResult refusedAsEmpty(const CliRun& r, const std::string& name) {
    return test::refusedWith(r, 2, {name, "an empty value"});
}

TEST(EmptyValues, EveryFlagGivenEmptyIsExit2NamingIt) {
    test::GuardBox box;
    const std::vector<std::string> flags = valueFlags(box.dir.path(), "render");
    ASSERT_GE(flags.size(), 40u) << "the help lists the render's flags";
    for (const std::string& flag : flags) {
        if (flag == "--output") continue;
        const std::string res = flag == "--res" ? "" : "32x24";
        EXPECT_TRUE(refusedAsEmpty(test::runIn(box.dir.path(), box.render("-o o.exr " + flag + " ''", res)), flag));
    }
    for (const std::string flag : {"--layers", "--exposure", "--grid"})  // --flag= is the same empty value
        EXPECT_TRUE(refusedAsEmpty(test::runIn(box.dir.path(), box.render("-o o.exr " + flag + "=")), flag));
    EXPECT_TRUE(refusedAsEmpty(test::runIn(box.dir.path(), box.render("-o ''")), "--output"));
    EXPECT_TRUE(refusedAsEmpty(test::runIn(box.dir.path(), "render '' -o o.exr"), "input"));
    // JSON logs get the refusal as a JSON line.
    const CliRun json = test::runIn(box.dir.path(), box.render("-o o.exr --layers '' --log-format json"));
    EXPECT_EQ(json.code, 2);
    EXPECT_TRUE(test::contains(json.err, "\"--layers: an empty value")) << json.err;
    EXPECT_TRUE(test::leftNothingIn(box.dir.path()));
}

TEST(EmptyValues, TheOtherSubcommandsFollowTheRule) {
    test::GuardBox box;
    EXPECT_TRUE(refusedAsEmpty(test::runIn(box.dir.path(), "info ''"), "input"));
    EXPECT_TRUE(refusedAsEmpty(test::runIn(box.dir.path(), "merge a.exr '' -o m.exr"), "tiles"));
    EXPECT_TRUE(refusedAsEmpty(test::runIn(box.dir.path(), "merge a.exr -o ''"), "--output"));
    for (const std::string& flag : valueFlags(box.dir.path(), "submit"))
        EXPECT_TRUE(refusedAsEmpty(test::runIn(box.dir.path(), "submit --dry-run " + flag + " '' -- " +
                                                                   box.render("-o o.exr")),
                                   flag));
}

TEST(EmptyValues, EveryStringFieldOfASceneGivenEmptyIsExit2NamingIt) {
    test::GuardBox box;
    for (const std::string field :
         {"vdb", "frames", "grid", "medium.levelset", "medium.emission_grid", "medium.temperature_grid",
          "medium.blackbody_mode", "medium.color_grid", "render.traversal", "render.interpolation",
          "render.shadow_estimator", "render.light_cache"}) {
        const std::size_t dot = field.find('.');
        const std::string json = dot == std::string::npos
                                     ? "{\"" + field + "\": \"\"}"
                                     : "{\"" + field.substr(0, dot) + "\": {\"" + field.substr(dot + 1) + "\": \"\"}}";
        test::writeFile(box.dir.file("shot.json"), json);
        EXPECT_TRUE(test::refusedWith(test::runIn(box.dir.path(), box.render("-o o.exr --scene shot.json")), 2,
                                      {"shot.json", field, "\"\""}))
            << json;
    }
    test::writeFile(box.dir.file("shot.json"), R"({"lights": [{"type": ""}]})");
    EXPECT_TRUE(test::refusedWith(test::runIn(box.dir.path(), box.render("-o o.exr --scene shot.json")), 2,
                                  {"lights[0].type", "\"\""}));
}

TEST(EmptyValues, AnEmptyEnvironmentVariableIsUnset) {
    test::GuardBox box;
    const CliRun r = test::runIn(box.dir.path(), box.render("-o o.exr --preview o.png"), 65536, 120,
                                 "OCIO= VDBMARCH_PROGRESS_INTERVAL=");
    EXPECT_EQ(r.code, 0) << r.err;
}

}  // namespace
}  // namespace vdbmarch
