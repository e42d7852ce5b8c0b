/// @file Cli_test.cpp
/// The real `vdbmarch` binary from outside: help, exit codes (0 ok, 2 usage, 3 input,
/// 4 output), one-line errors naming the culprit, nothing left behind on failure, `info`
/// as text and JSON, and what `-v` logs. Every render is 32x24 or smaller.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <limits>
#include <ostream>
#include <random>
#include <regex>
#include <string>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"
#include "support/SharedData.h"

namespace {

using namespace vdbmarch;
using test::CliScratch;
using test::q;
namespace fs = std::filesystem;

using test::contains;

/// A small valid input: a 6^3 box of density 1 in a fresh folder, and the -o target.
struct Fixture {
    CliScratch dir;
    std::string vdb = dir.file("box.vdb");
    std::string exr = dir.file("out.exr");
    Fixture() {
        openvdb::initialize();
        openvdb::io::File f(vdb);
        f.write({test::makeBox(openvdb::Coord(0), openvdb::Coord(5), 1.0f)});
        f.close();
    }
    /// `render box.vdb -o out.exr [--res 32x24] ` + extra.
    std::string render(const std::string& extra, bool smallRes = true) const {
        return "render " + q(vdb) + " -o " + q(exr) + (smallRes ? " --res 32x24 " : " ") + extra;
    }
};

// ---------------------------------------------------------------------------------------

TEST(Cli, HelpExitsZeroAndListsExitCodes) {
    for (const char* args : {"--help", "render --help"}) {
        std::string out, err;
        EXPECT_EQ(test::runCli(args, &out, &err), 0) << args;
        EXPECT_TRUE(contains(out, "0 success")) << args << "\n" << out;
        EXPECT_TRUE(contains(out, "2 usage error")) << args << "\n" << out;
        EXPECT_TRUE(contains(out, "3 input error")) << args << "\n" << out;
        EXPECT_TRUE(contains(out, "4 output error")) << args << "\n" << out;
        EXPECT_TRUE(contains(out, "OpenVDB")) << args << ": the versions line is missing";
        EXPECT_TRUE(err.empty()) << err;
    }
    std::string out;
    ASSERT_EQ(test::runCli("render --help", &out), 0);
    for (const char* flag : {"--res", "--grid", "--light", "--spp", "--traversal", "--compression", "-v"})
        EXPECT_TRUE(contains(out, flag)) << flag;
}

TEST(Cli, VersionExitsZero) {
    std::string out;
    EXPECT_EQ(test::runCli("--version", &out), 0);
    EXPECT_EQ(out.rfind("vdbmarch ", 0), 0u) << out;
}

TEST(Cli, BadFlagIsUsageErrorOnOneLine) {
    Fixture fx;
    std::string err;
    EXPECT_EQ(test::runCli(fx.render("--bogus-flag"), nullptr, &err), 2);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, "--bogus-flag")) << err;
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));

    EXPECT_EQ(test::runCli("", nullptr, &err), 2);  // no subcommand
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_EQ(test::runCli("render " + q(fx.vdb), nullptr, &err), 2);  // no -o
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, "-o")) << err;
    EXPECT_EQ(test::runCli("render -o " + q(fx.exr), nullptr, &err), 2);  // no input
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
}

struct BadValue {
    const char* flag;
    const char* value;
};
void PrintTo(const BadValue& b, std::ostream* os) { *os << b.flag << " " << b.value; }

class CliBadValue : public ::testing::TestWithParam<BadValue> {};

TEST_P(CliBadValue, IsUsageErrorNamingTheFlag) {
    const BadValue& p = GetParam();
    Fixture fx;
    std::string err;
    // --res is given once only: a second --res would be a different error (CLI11's count).
    const bool isRes = std::string(p.flag) == "--res";
    EXPECT_EQ(test::runCli(fx.render(std::string(p.flag) + " " + q(p.value), !isRes), nullptr, &err), 2);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, p.flag)) << err;
    EXPECT_TRUE(contains(err, p.value)) << err;
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
}

INSTANTIATE_TEST_SUITE_P(Values, CliBadValue,
                         ::testing::Values(BadValue{"--g", "1.5"}, BadValue{"--g", "-1"}, BadValue{"--res", "0x10"},
                                           BadValue{"--res", "64x"}, BadValue{"--light", "0,0,0,1"},
                                           BadValue{"--light", "0,1,0"}, BadValue{"--spp", "1.5"},
                                           BadValue{"--spp", "0"}, BadValue{"--traversal", "foo"},
                                           BadValue{"--interpolation", "cubic"}, BadValue{"--fov", "180"},
                                           BadValue{"--step", "0"}, BadValue{"--seed", "-1"},
                                           BadValue{"--density-scale", "-1"}, BadValue{"--eye", "1,2"},
                                           BadValue{"--threads", "x"}, BadValue{"--compression", "foo"}),
                         [](const ::testing::TestParamInfo<BadValue>& i) {
                             std::string n = std::string(i.param.flag).substr(2) + "_" + std::to_string(i.index);
                             for (char& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

TEST(Cli, MissingInputIsInputError) {
    Fixture fx;
    const std::string missing = fx.dir.file("missing.vdb");
    std::string err;
    EXPECT_EQ(test::runCli("render " + q(missing) + " -o " + q(fx.exr) + " --res 32x24", nullptr, &err), 3);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, missing)) << err;
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
}

TEST(Cli, DirectoryAsInputIsInputError) {
    Fixture fx;
    std::string err;
    EXPECT_EQ(test::runCli("render " + q(fx.dir.path()) + " -o " + q(fx.exr) + " --res 32x24", nullptr, &err), 3);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, "directory")) << err;
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
}

TEST(Cli, CorruptFilesAreInputErrors) {
    Fixture fx;
    std::mt19937 rng(12345);  // fixed seed: the same bytes every run
    std::string bytes(64 * 1024, '\0');
    for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
    const std::string random = fx.dir.file("random.vdb");
    test::writeFile(random, bytes);
    const std::string empty = fx.dir.file("empty.vdb");
    test::writeFile(empty, "");
    // Valid magic number, garbage after it.
    const std::string magic = fx.dir.file("magic.vdb");
    test::writeFile(magic, std::string("\x20\x42\x44\x56\0\0\0\0", 8) + bytes.substr(0, 4096));
    for (const std::string& path : {random, empty, magic}) {
        const test::CliRun r = test::runGuarded("render " + q(path) + " -o " + q(fx.exr) + " --res 32x24", 60);
        EXPECT_EQ(r.code, 3) << path << ": " << r.err;
        EXPECT_TRUE(test::isOneErrorLine(r.err)) << path;
        EXPECT_LT(r.errBytes, 4096u) << path << ": the one-line error must stay short";
        EXPECT_TRUE(contains(r.err, path)) << r.err;
        // `render` writes nothing to stdout; a library's log line there would also break
        // `info --json` pipelines.
        EXPECT_TRUE(r.out.empty()) << path << ": stdout: " << r.out;
        EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
    }
}

TEST(Cli, TruncatedRealFileIsInputErrorAndDoesNotCrash) {
    const std::string src = test::sharedVdb("openvdb_sample_smoke1_houdini_lib1.1.vdb");
    if (!fs::exists(src)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data not found: " << src;
    Fixture fx;
    const std::string whole = test::readFile(src);
    const std::string half = fx.dir.file("smoke1-half.vdb");
    test::writeFile(half, whole.substr(0, whole.size() / 2));
    const test::CliRun r = test::runGuarded("render " + q(half) + " -o " + q(fx.exr) + " --res 32x24", 60);
    EXPECT_EQ(r.code, 3) << "a truncated file must be refused, not rendered from partial data; stderr: " << r.err;
    EXPECT_TRUE(test::isOneErrorLine(r.err));
    EXPECT_TRUE(contains(r.err, half)) << r.err;
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));

    const test::CliRun info = test::runGuarded("info " + q(half), 60);
    EXPECT_EQ(info.code, 3) << info.out;
}

TEST(Cli, OtherTruncatedRealFilesAreInputErrors) {
    Fixture fx;
    for (const char* name : {"houdini15_fog_sphere_filever223.vdb", "openvdb7_double_precision_dense_smoke.vdb"}) {
        const std::string src = test::sharedVdb(name);
        if (!fs::exists(src)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data not found: " << src;
        const std::string whole = test::readFile(src);
        for (const std::size_t keep : {whole.size() / 2, whole.size() / 10 * 9, whole.size() - 1}) {
            const std::string cut = fx.dir.file("cut.vdb");
            test::writeFile(cut, whole.substr(0, keep));
            const test::CliRun r = test::runGuarded("render " + q(cut) + " -o " + q(fx.exr) + " --res 16x12", 60);
            EXPECT_EQ(r.code, 3) << name << " cut to " << keep << " of " << whole.size() << " bytes: " << r.err;
            EXPECT_TRUE(test::isOneErrorLine(r.err)) << name;
            EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
            fs::remove(fx.exr);  // so that one failure is reported once, not again each round
        }
    }
}

TEST(Cli, UnwritableOutputIsOutputError) {
    Fixture fx;
    std::string err;
    EXPECT_EQ(test::runCli("render " + q(fx.vdb) + " -o /nonexistent/x.exr --res 32x24", nullptr, &err), 4);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, "/nonexistent")) << err;
    EXPECT_FALSE(fs::exists("/nonexistent/x.exr"));

    // The output is a folder (named like an EXR: other names are usage errors, exit 2).
    const std::string folder = fx.dir.file("folder.exr");
    fs::create_directory(folder);
    EXPECT_EQ(test::runCli("render " + q(fx.vdb) + " -o " + q(folder) + " --res 32x24", nullptr, &err), 4);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, folder)) << err;
    fs::remove(folder);
    // The output's folder is a file.
    EXPECT_EQ(test::runCli("render " + q(fx.vdb) + " -o " + q(fx.vdb + "/x.exr") + " --res 32x24", nullptr, &err), 4);
    EXPECT_TRUE(test::isOneErrorLine(err));
    // A bad preview target fails the same way before anything is written.
    EXPECT_EQ(test::runCli(fx.render("--preview /nonexistent/p.png"), nullptr, &err), 4);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(test::leftNothingIn(fx.dir.path()));
}

TEST(Cli, BadSceneFileIsUsageError) {
    Fixture fx;
    struct Case {
        const char* file;
        const char* text;
        const char* mentions;
    };
    for (const Case& c : {Case{"invalid.json", "{\"vdb\": ", "invalid JSON"},
                          Case{"unknown.json", "{\"camra\": {\"fov\": 30}}", "camra"},
                          Case{"nested.json", "{\"render\": {\"sppp\": 4}}", "sppp"},
                          Case{"type.json", "{\"medium\": {\"g\": \"big\"}}", "medium.g"},
                          Case{"range.json", "{\"medium\": {\"g\": 1.5}}", "medium.g"},
                          Case{"array.json", "[1, 2]", "object"}}) {
        const std::string scene = fx.dir.file(c.file);
        test::writeFile(scene, c.text);
        std::string err;
        EXPECT_EQ(test::runCli(fx.render("--scene " + q(scene)), nullptr, &err), 2) << c.file << ": " << err;
        EXPECT_TRUE(test::isOneErrorLine(err)) << c.file;
        EXPECT_TRUE(contains(err, c.file)) << c.file << ": the message must name the scene file: " << err;
        EXPECT_TRUE(contains(err, c.mentions)) << c.file << ": " << err;
        EXPECT_TRUE(test::leftNothingIn(fx.dir.path())) << c.file;
    }
    std::string err;
    EXPECT_EQ(test::runCli(fx.render("--scene " + q(fx.dir.file("none.json"))), nullptr, &err), 2);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, "none.json")) << err;
    // An unknown field gets a suggestion.
    test::writeFile(fx.dir.file("suggest.json"), "{\"camra\": {}}");
    test::runCli(fx.render("--scene " + q(fx.dir.file("suggest.json"))), nullptr, &err);
    EXPECT_TRUE(contains(err, "camera")) << err;
}

TEST(Cli, SceneFileRenders) {
    Fixture fx;
    const std::string scene = fx.dir.file("ok.json");
    test::writeFile(scene, "{\"vdb\": \"box.vdb\", \"camera\": {\"width\": 20, \"height\": 10}}");
    std::string err;
    ASSERT_EQ(test::runCli("render --scene " + q(scene) + " -o " + q(fx.exr), nullptr, &err), 0) << err;
    auto in = OIIO::ImageInput::open(fx.exr);
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().width, 20);  // the relative vdb resolved against the scene's folder
    EXPECT_EQ(in->spec().height, 10);
    in->close();
    EXPECT_TRUE(test::filesContaining(fx.dir.path(), ".vdbmarch-tmp").empty());
}

TEST(Cli, InfoTextAndJsonOnTheHoudiniFile) {
    const std::string path = test::sharedVdb("houdini20.5_three_grids_same_name_density.vdb");
    if (!fs::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data not found: " << path;
    std::string out, err;
    ASSERT_EQ(test::runCli("info " + q(path), &out, &err), 0) << err;
    EXPECT_TRUE(err.empty()) << err;
    EXPECT_TRUE(contains(out, "3 grids")) << out;
    for (const char* s : {"density[0] (float, fog volume)", "density[1] (float, fog volume)",
                          "density[2] (float, fog volume)", "491 active voxels", "2222 active voxels",
                          "803 active voxels", "[-9, -13, -9] .. [9, 5, 12]"})
        EXPECT_TRUE(contains(out, s)) << s << "\n" << out;

    ASSERT_EQ(test::runCli("info --json " + q(path), &out, &err), 0) << err;
    const nlohmann::json j = nlohmann::json::parse(out);  // throws (fails the test) if not JSON
    EXPECT_EQ(j.at("file"), path);
    const auto& grids = j.at("grids");
    ASSERT_EQ(grids.size(), 3u);
    const std::uint64_t voxels[] = {491, 2222, 803};
    for (int i = 0; i < 3; ++i) {
        SCOPED_TRACE("grid " + std::to_string(i));
        EXPECT_EQ(grids[i].at("name"), "density");
        EXPECT_EQ(grids[i].at("label"), "density[" + std::to_string(i) + "]");
        EXPECT_EQ(grids[i].at("type"), "float");
        EXPECT_EQ(grids[i].at("class"), "fog volume");
        EXPECT_EQ(grids[i].at("half"), false);
        EXPECT_EQ(grids[i].at("empty"), false);
        EXPECT_EQ(grids[i].at("active_voxels").get<std::uint64_t>(), voxels[i]);
        EXPECT_NEAR(grids[i].at("voxel_size")[0].get<double>(), 0.1, 1e-6);  // stored as float 0.1
    }
    EXPECT_EQ(grids[0].at("index_bbox"), nlohmann::json::parse("[[-5,-5,-5],[5,5,5]]"));
    EXPECT_EQ(grids[1].at("index_bbox"), nlohmann::json::parse("[[-9,-13,-9],[9,5,12]]"));
    // World box of the voxels' extent: index [-5.5, 5.5] · 0.1 + (4, 0, 0) (PROVENANCE: T=[4,0,0]).
    EXPECT_NEAR(grids[0].at("world_bbox")[0][0].get<double>(), 3.45, 1e-6);
    EXPECT_NEAR(grids[0].at("world_bbox")[1][0].get<double>(), 4.55, 1e-6);
    EXPECT_NEAR(grids[2].at("world_bbox")[0][0].get<double>(), -0.55, 1e-6);
}

TEST(Cli, InfoReportsEmptyAndNonScalarGrids) {
    const std::string path = test::sharedVdb("blender_mantaflow_smoke_lib8_24grids_0001.vdb");
    if (!fs::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data not found: " << path;
    std::string out, err;
    ASSERT_EQ(test::runCli("info --json " + q(path), &out, &err), 0) << err;
    const nlohmann::json j = nlohmann::json::parse(out);
    ASSERT_EQ(j.at("grids").size(), 24u);
    // Roles by name and type: what the artist could render, and the flags for it.
    for (const auto& g : j.at("grids")) {
        const std::string name = g.at("name");
        const char* role = name == "density" ? "density" : name == "temperature" ? "temperature"
                         : name == "color_r" ? "colour" : name == "velocity" ? "velocity" : name == "flame" ? "emission"
                         : nullptr;
        if (role) {
            EXPECT_EQ(g.value("role", ""), role) << name;
        }
        if (name == "flags" || name == "phi_obstacle") {
            EXPECT_FALSE(g.contains("role")) << name;
        }
    }
    std::string text;
    ASSERT_EQ(test::runCli("info " + q(path), &text, &err), 0) << err;
    EXPECT_TRUE(contains(text, "  temperature (float as half, fog volume), looks like temperature\n")) << text;
    EXPECT_TRUE(contains(text, "  fire and colour: render with --emission-grid emission --temperature-grid temperature "
                               "--color-grid color_r,color_g,color_b\n"))
        << "the empty flame is passed over: " << text;
    int empties = 0;
    for (const auto& g : j.at("grids")) {
        const std::string name = g.at("name");
        if (name == "density") {
            EXPECT_EQ(g.at("active_voxels"), 1665);
            EXPECT_EQ(g.at("half"), true);
        }
        if (name == "flags") {
            EXPECT_EQ(g.at("type"), "int32");
        }
        if (name == "velocity") {
            EXPECT_EQ(g.at("type"), "vec3s");
        }
        if (g.at("empty") == true) {
            ++empties;
            EXPECT_EQ(g.at("active_voxels"), 0) << name;
            EXPECT_FALSE(g.contains("index_bbox")) << name;
        }
    }
    EXPECT_EQ(empties, 5);  // flame, fuel, fuel_inflow, react, react_inflow (PROVENANCE.md)
}

TEST(Cli, ExposureOutsideItsRangeIsAUsageError) {
    for (const char* value : {"65", "-70", "nan", "x"}) {
        std::string err;
        EXPECT_EQ(test::runCli(std::string("render in.vdb -o o.exr --preview p.png --exposure ") + value, nullptr, &err),
                  2)
            << value;
        EXPECT_TRUE(test::isOneErrorLine(err)) << err;
        EXPECT_TRUE(contains(err, "--exposure")) << err;
    }
}

TEST(Cli, InfoOnMissingFileIsInputError) {
    std::string err;
    EXPECT_EQ(test::runCli("info " + q(test::tempDir() + "/nope.vdb"), nullptr, &err), 3);
    EXPECT_TRUE(test::isOneErrorLine(err));
    EXPECT_TRUE(contains(err, "nope.vdb")) << err;
}

TEST(Cli, QuietByDefaultVerboseLogsTheFigures) {
    Fixture fx;
    std::string out, err;
    ASSERT_EQ(test::runCli(fx.render(""), &out, &err), 0) << err;
    EXPECT_TRUE(err.empty()) << "a clean render prints nothing: " << err;
    EXPECT_TRUE(out.empty()) << out;
    ASSERT_TRUE(fs::exists(fx.exr));

    ASSERT_EQ(test::runCli(fx.render("-v --traversal hdda"), &out, &err), 0) << err;
    EXPECT_TRUE(std::regex_search(err, std::regex("loaded grid 'density' .* in [0-9.]+ s"))) << err;
    EXPECT_TRUE(contains(err, "216 active voxels")) << err;  // 6^3
    EXPECT_TRUE(contains(err, "traversal: hdda")) << err;
    EXPECT_TRUE(std::regex_search(err, std::regex("[0-9.e+]+ rays/s"))) << err;
    EXPECT_TRUE(std::regex_search(err, std::regex("[0-9.e+]+ samples/s"))) << err;
    EXPECT_TRUE(contains(err, "32x24")) << err;
    EXPECT_FALSE(contains(err, "error")) << err;

    ASSERT_EQ(test::runCli(fx.render("-v --traversal dda"), &out, &err), 0) << err;
    EXPECT_TRUE(contains(err, "traversal: dda")) << err;
    EXPECT_TRUE(test::filesContaining(fx.dir.path(), ".vdbmarch-tmp").empty());
}

TEST(Cli, WarningsArePrintedButTheRenderSucceeds) {
    CliScratch dir;
    auto g = test::makeBox(openvdb::Coord(0), openvdb::Coord(3), 1.0f);
    g->tree().setValueOn(openvdb::Coord(1), std::numeric_limits<float>::quiet_NaN());
    const std::string vdb = dir.file("nan.vdb");
    {
        openvdb::io::File f(vdb);
        f.write({g});
    }
    const std::string exr = dir.file("nan.exr");
    std::string err;
    ASSERT_EQ(test::runCli("render " + q(vdb) + " -o " + q(exr) + " --res 16x12", nullptr, &err), 0) << err;
    EXPECT_EQ(test::lineCount(err), 1) << err;
    EXPECT_EQ(err.rfind("vdbmarch: warning: ", 0), 0u) << err;
    EXPECT_TRUE(contains(err, "NaN")) << err;
    EXPECT_TRUE(fs::exists(exr));
}

TEST(Cli, SuccessfulRenderIsAValidExrAndLeavesNoTemporary) {
    Fixture fx;
    std::string err;
    ASSERT_EQ(test::runCli(fx.render("--compression piz --half"), nullptr, &err), 0) << err;
    auto in = OIIO::ImageInput::open(fx.exr);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.width, 32);
    EXPECT_EQ(spec.height, 24);
    ASSERT_EQ(spec.nchannels, 4);
    EXPECT_EQ(spec.channelnames[3], "A");
    EXPECT_EQ(spec.format, OIIO::TypeDesc::HALF);
    EXPECT_EQ(spec.get_string_attribute("compression"), "piz");
    std::vector<float> px(std::size_t(spec.width) * spec.height * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data()));
    float maxA = 0;
    for (std::size_t i = 3; i < px.size(); i += 4) maxA = std::max(maxA, px[i]);
    EXPECT_GT(maxA, 0.01f);  // the default camera frames the box: some pixel is covered
    EXPECT_LE(maxA, 1.0f);
    in->close();
    EXPECT_TRUE(test::filesContaining(fx.dir.path(), ".vdbmarch-tmp").empty());
}

}  // namespace
