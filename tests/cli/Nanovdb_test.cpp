/// @file Nanovdb_test.cpp
/// NanoVDB input through the binary (model.md §11): every shared .vdb and pyro cache
/// converted by NanoVDB's own nanovdb_convert renders bit for bit as its .vdb (or is
/// refused alike); a quantised .nvdb renders as the .vdb nanovdb_convert writes back from
/// it; the HDDA and the dense DDA, and 1 and 3 threads, agree on a .nvdb; emission and
/// colour grids and sequences read from .nvdb; `info` lists its grids; a corrupt one is
/// one line and exit 3.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <vector>

#include "cli/ExrPixels.h"
#include "cli/PipelineTestSupport.h"
#include "support/SharedData.h"

namespace vdbmarch {
namespace {

using test::q;

/// nanovdb_convert ARGS IN OUT (NanoVDB's tool, Debian libnanovdb-tools).
void convert(const std::string& args, const std::string& in, const std::string& out) {
    const std::string cmd = "nanovdb_convert -f " + args + " " + q(in) + " " + q(out) + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

struct Rendered {
    int code = 0;
    std::string err;
    std::vector<float> rgb;
};

Rendered render(const std::string& input, const std::string& flags, const test::CliScratch& dir, const std::string& tag) {
    Rendered r;
    const std::string exr = dir.file(tag + ".exr");
    r.code = test::runCli("render " + q(input) + " -o " + q(exr) + " " + flags, nullptr, &r.err);
    if (r.code == 0) r.rgb = test::rgbOf(exr);
    return r;
}

/// The same pixels to the bit, or the same refusal (exit code, one line each).
::testing::AssertionResult sameRender(const Rendered& a, const Rendered& b) {
    if (a.code != b.code) return ::testing::AssertionFailure() << "exit " << a.code << " vs " << b.code << ": " << a.err << b.err;
    if (a.code != 0) {
        if (std::count(b.err.begin(), b.err.end(), '\n') != 1) return ::testing::AssertionFailure() << "not one line: " << b.err;
        return ::testing::AssertionSuccess();
    }
    if (a.rgb.size() != b.rgb.size() || std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(float)) != 0)
        return ::testing::AssertionFailure() << "pixels differ";
    return ::testing::AssertionSuccess();
}

const std::string kRes = "--res 64x36 ";

TEST(Nanovdb, EverySharedFileRendersAsItsVdbBitForBit) {
    if (test::sharedVdbNames().empty()) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found";
    test::CliScratch dir;
    for (const std::string& name : test::sharedVdbNames()) {
        SCOPED_TRACE(name);
        const std::string vdb = test::sharedVdb(name), nvdb = dir.file(name + ".nvdb");
        convert("", vdb, nvdb);
        // Level sets as fog, so that every file with a scalar grid renders.
        const std::string flags = kRes + "--levelset fog";
        EXPECT_TRUE(sameRender(render(vdb, flags, dir, "v"), render(nvdb, flags, dir, "n")));
    }
}

TEST(Nanovdb, FireAndColourGridsReadFromANvdb) {
    test::CliScratch dir;
    const std::string pyro = std::string(VDBMARCH_SOURCE_DIR) + "/tests/data/pyro/";
    struct Case {
        std::string file, flags;
    } cases[] = {
        {pyro + "embergen_fire_a_30.vdb", "--grid flames --sigma-s 6 --sigma-a 2 --emission-grid temperature "
                                          "--emission-scale 0.3 --temperature-grid temperature --temperature-scale 2500 "
                                          "--layers all"},
        {pyro + "openusd_densityAndHeat.vdb", "--up 0,0,1 --sigma-s 4 --sigma-a 1,2,3 --emission-grid heat "
                                              "--emission-color 1,0.4,0.1 --traversal dda --light-cache off"},
        {test::sharedVdb("blender_mantaflow_smoke_lib8_24grids_0001.vdb"),
         "--color-grid color_r,color_g,color_b --emission-grid emission --emission-scale 10 --temperature-grid "
         "temperature --temperature-scale 1500 --temperature-offset -0.7"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.file);
        if (!std::filesystem::exists(c.file)) VDBMARCH_SKIP_WITHOUT_SHARED() << "not found: " << c.file;
        const std::string nvdb = dir.file("terms.nvdb");
        convert("-b", c.file, nvdb);
        EXPECT_TRUE(sameRender(render(c.file, kRes + c.flags, dir, "v"), render(nvdb, kRes + c.flags, dir, "n")));
    }
}

TEST(Nanovdb, QuantisedGridsRenderAsTheVdbNanovdbConvertWritesBack) {
    const std::string vdb = test::sharedVdb("openvdb_sample_smoke1_houdini_lib1.1.vdb");
    if (!std::filesystem::exists(vdb)) VDBMARCH_SKIP_WITHOUT_SHARED() << "not found: " << vdb;
    test::CliScratch dir;
    for (const char* q : {"--fp4", "--fp8", "--fp16 -z", "--fpN -r 0.01 -b"}) {
        SCOPED_TRACE(q);
        const std::string nvdb = dir.file("q.nvdb"), back = dir.file("back.vdb");
        convert(q, vdb, nvdb);
        convert("", nvdb, back);
        const Rendered n = render(nvdb, kRes, dir, "n"), b = render(back, kRes, dir, "b"), v = render(vdb, kRes, dir, "v");
        EXPECT_TRUE(sameRender(b, n));
        // Not the original's pixels (the quantisation shows), but close to them.
        ASSERT_EQ(n.rgb.size(), v.rgb.size());
        double diff = 0, sum = 0;
        for (std::size_t i = 0; i < v.rgb.size(); ++i) {
            diff += std::abs(double(n.rgb[i]) - v.rgb[i]);
            sum += v.rgb[i];
        }
        EXPECT_LT(diff / sum, 0.05) << "mean relative difference";
    }
}

TEST(Nanovdb, TraversalsAndThreadCountsAgreeOnANvdb) {
    const std::string vdb = test::sharedVdb("openvdb_sample_smoke1_houdini_lib1.1.vdb");
    if (!std::filesystem::exists(vdb)) VDBMARCH_SKIP_WITHOUT_SHARED() << "not found: " << vdb;
    test::CliScratch dir;
    const std::string nvdb = dir.file("s.nvdb");
    convert("-c full", vdb, nvdb);
    const std::string flags = kRes + "--point-light 0,20,0,400 --light 0,1,0,1 ";
    const Rendered hdda = render(nvdb, flags + "--traversal hdda --threads 1", dir, "h");
    EXPECT_TRUE(sameRender(hdda, render(nvdb, flags + "--traversal dda --threads 3", dir, "d")));
    EXPECT_TRUE(sameRender(hdda, render(vdb, flags + "--traversal dda --threads 2", dir, "v")));
}

TEST(Nanovdb, SequencesAndScenesReadNvdbFrames) {
    const std::string vdb = test::sharedVdb("openvdb_sample_smoke1_houdini_lib1.1.vdb");
    if (!std::filesystem::exists(vdb)) VDBMARCH_SKIP_WITHOUT_SHARED() << "not found: " << vdb;
    test::CliScratch dir;
    convert("", vdb, dir.file("f.0001.nvdb"));
    convert("-z", vdb, dir.file("f.0002.nvdb"));
    std::string err;
    ASSERT_EQ(test::runCli("render " + q(dir.file("f.####.nvdb")) + " --frames 1-2 -o " + q(dir.file("o.####.exr")) +
                               " " + kRes, nullptr, &err), 0) << err;
    const std::vector<float> a = test::rgbOf(dir.file("o.0001.exr")), b = test::rgbOf(dir.file("o.0002.exr"));
    EXPECT_EQ(a, b);
    // A scene file's `vdb` may name one.
    std::ofstream(dir.file("scene.json")) << "{\"vdb\": \"" << dir.file("f.0001.nvdb") << "\"}";
    const std::string exr = dir.file("s.exr");
    ASSERT_EQ(test::runCli("render --scene " + q(dir.file("scene.json")) + " -o " + q(exr) + " " + kRes, nullptr, &err), 0)
        << err;
    EXPECT_EQ(test::rgbOf(exr), a);
}

/// Every match of `pattern` in `text`, in order.
std::vector<std::string> matches(const std::string& text, const std::string& pattern) {
    std::vector<std::string> out;
    const std::regex re(pattern);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator(); ++it)
        out.push_back(it->str());
    return out;
}

TEST(Nanovdb, InfoListsItsGridsWithTypeCodecAndValues) {
    const std::string vdb = test::sharedVdb("houdini20.5_three_grids_same_name_density.vdb");
    if (!std::filesystem::exists(vdb)) VDBMARCH_SKIP_WITHOUT_SHARED() << "not found: " << vdb;
    test::CliScratch dir;
    const std::string nvdb = dir.file("three.nvdb");
    convert("-b --fp8", vdb, nvdb);
    std::string out, err;
    ASSERT_EQ(test::runCli("info " + q(nvdb), &out, &err), 0) << err;
    EXPECT_NE(out.find("3 grids"), std::string::npos) << out;
    EXPECT_NE(out.find("density[2]"), std::string::npos) << out;
    EXPECT_NE(out.find("NanoVDB fp8 blosc"), std::string::npos) << out;
    EXPECT_NE(out.find("values "), std::string::npos) << out;
    std::string vout;
    ASSERT_EQ(test::runCli("info " + q(vdb), &vout, &err), 0) << err;
    // The same active voxels and boxes as the .vdb's own listing, grid by grid.
    for (const std::string& pattern : {std::string("[0-9]+ active voxels"), std::string("index bbox [^\n]*")}) {
        EXPECT_EQ(matches(out, pattern), matches(vout, pattern)) << pattern;
        EXPECT_EQ(matches(out, pattern).size(), 3u) << pattern;
    }
}

TEST(Nanovdb, ACorruptNvdbIsOneLineAndExit3) {
    const std::string vdb = test::sharedVdb("openvdb_sample_smoke1_houdini_lib1.1.vdb");
    if (!std::filesystem::exists(vdb)) VDBMARCH_SKIP_WITHOUT_SHARED() << "not found: " << vdb;
    test::CliScratch dir;
    const std::string nvdb = dir.file("c.nvdb");
    convert("-c full", vdb, nvdb);
    std::ifstream in(nvdb, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    auto variant = [&](const std::string& name, std::string b) {
        std::ofstream(dir.file(name), std::ios::binary).write(b.data(), std::streamsize(b.size()));
        return dir.file(name);
    };
    std::string flipped = bytes;
    flipped[bytes.size() / 2] = char(flipped[bytes.size() / 2] ^ 1);
    const std::pair<std::string, std::string> cases[] = {
        {variant("half.nvdb", bytes.substr(0, bytes.size() / 2)), "truncated"},
        {variant("flip.nvdb", flipped), "checksum does not match"},
        {variant("text.nvdb", "not a nanovdb file"), "not a NanoVDB file"},
    };
    for (const auto& [file, why] : cases) {
        std::string err;
        const std::string exr = dir.file("x.exr");
        EXPECT_EQ(test::runCli("render " + q(file) + " -o " + q(exr) + " " + kRes, nullptr, &err), 3) << err;
        EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
        EXPECT_NE(err.find(why), std::string::npos) << err;
        EXPECT_FALSE(std::filesystem::exists(exr));
    }
}

}  // namespace
}  // namespace vdbmarch
