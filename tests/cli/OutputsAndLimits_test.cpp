/// @file OutputsAndLimits_test.cpp
/// The real binary against issue #5's outputs, flags and caps: output formats checked
/// before loading, CLI11's errors in our format, the memory budget, the step and ray caps,
/// finite results, thread counts, long file names and hostile scene-file sources. Every
/// refusal is exit 2 (or 4 for an unwritable name), one line, fast, naming the culprit.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"

namespace {

using namespace vdbmarch;
using test::CliRun;
using test::CliScratch;
using test::contains;
using test::q;
namespace fs = std::filesystem;

/// A 6^3 box of density 1 in a fresh folder.
struct Box {
    CliScratch dir;
    std::string vdb = dir.file("box.vdb");
    Box() {
        openvdb::initialize();
        openvdb::io::File f(vdb);
        f.write({test::makeBox(openvdb::Coord(0), openvdb::Coord(5), 1.0f)});
        f.close();
    }
    std::string render(const std::string& extra, const std::string& out = "out.exr",
                       const std::string& res = "32x24") const {
        return "render " + q(vdb) + " -o " + q(dir.file(out)) + " --res " + res + " " + extra;
    }
};

/// Exit `code`, exactly one error line containing every `needles`, quickly.
::testing::AssertionResult refused(const CliRun& r, int code, const std::vector<std::string>& needles,
                                   double maxSeconds = 10) {
    if (r.code != code) return ::testing::AssertionFailure() << "exit " << r.code << ", expected " << code << ": " << r.err;
    if (auto one = test::isOneErrorLine(r.err); !one) return one;
    for (const auto& n : needles)
        if (!contains(r.err, n)) return ::testing::AssertionFailure() << "no '" << n << "' in: " << r.err;
    if (r.seconds > maxSeconds) return ::testing::AssertionFailure() << "took " << r.seconds << " s: " << r.err;
    return ::testing::AssertionSuccess();
}

/// Reads an EXR fully; empty when it is not a complete, readable image.
std::vector<float> readExr(const std::string& path, int* w = nullptr, int* h = nullptr) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return {};
    const OIIO::ImageSpec spec = in->spec();
    std::vector<float> px(std::size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data())) return {};
    if (w) *w = spec.width;
    if (h) *h = spec.height;
    return px;
}

// ---- output formats, before loading

TEST(CliOutputs, ExrOutputMustEndInExrCheckedBeforeLoading) {
    Box box;
    for (const char* name : {"a.txt", "noext", "wrong.png", "image.exr.tmp"}) {
        const CliRun r = test::runGuarded(box.render("", name), 30);
        EXPECT_TRUE(refused(r, 2, {box.dir.file(name), ".exr", "--preview"}, 5)) << name;
        EXPECT_TRUE(test::leftNothingIn(box.dir.path())) << name;
        EXPECT_FALSE(fs::exists(box.dir.file(name))) << name;
    }
    // Before loading: a missing input would be exit 3, the bad output wins.
    const CliRun r = test::runGuarded("render " + q(box.dir.file("missing.vdb")) + " -o " + q(box.dir.file("x.png")), 30);
    EXPECT_TRUE(refused(r, 2, {"x.png", ".exr"}));
    // Any case of .exr is an EXR.
    ASSERT_EQ(test::runGuarded(box.render("", "upper.EXR"), 30).code, 0);
    EXPECT_FALSE(readExr(box.dir.file("upper.EXR")).empty());
}

TEST(CliOutputs, UnknownPreviewFormatIsRefusedBeforeLoadingListingTheAcceptedOnes) {
    Box box;
    for (const char* name : {"x.bmpx", "noext", "p.exr"}) {
        const std::string preview = box.dir.file(name);
        const CliRun r = test::runGuarded(box.render("--preview " + q(preview)), 30);
        EXPECT_TRUE(refused(r, 2, {preview, ".png", ".jpg", ".tif"}, 5)) << name;
        EXPECT_FALSE(contains(r.err, "vdbmarch-tmp")) << "the message must name the user's path: " << r.err;
        EXPECT_TRUE(test::leftNothingIn(box.dir.path())) << name;
    }
    const CliRun r = test::runGuarded(box.render("--preview " + q(box.dir.file("p.PNG"))), 30);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(fs::exists(box.dir.file("p.PNG")));
}

TEST(CliOutputs, LongBasenamesFitTheTemporaryOrAreRefusedUpFront) {
    Box box;
    // 250 bytes: fits NAME_MAX (255), but the old temporary ".name.vdbmarch-tmp-PID-N.exr" did not.
    const std::string longName = std::string(246, 'n') + ".exr";
    CliRun r = test::runGuarded(box.render("--preview " + q(box.dir.file(std::string(246, 'p') + ".png")), longName), 30);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_FALSE(readExr(box.dir.file(longName)).empty());
    EXPECT_TRUE(fs::exists(box.dir.file(std::string(246, 'p') + ".png")));
    EXPECT_TRUE(test::filesContaining(box.dir.path(), "vdbmarch-").empty());
    fs::remove(box.dir.file(longName));
    fs::remove(box.dir.file(std::string(246, 'p') + ".png"));

    // Over NAME_MAX itself: an output error (4) naming the path, before the render.
    const std::string tooLong = std::string(300, 'x') + ".exr";
    r = test::runGuarded(box.render("", tooLong), 30);
    EXPECT_TRUE(refused(r, 4, {tooLong, "255"}, 5));
    EXPECT_TRUE(test::leftNothingIn(box.dir.path()));
}

// ---- CLI11's errors

TEST(CliErrors, ParserErrorsAreOneLinePointingToHelp) {
    Box box;
    struct Case {
        std::string args;
        std::string says;
        std::string help;
    };
    for (const Case& c : {Case{"", "A subcommand is required", "(see vdbmarch --help)"},
                          Case{"bogus", "subcommand", "(see vdbmarch --help)"},
                          Case{box.render("extra-positional"), "extra-positional", "(see vdbmarch render --help)"},
                          Case{box.render("--no-such-flag"), "--no-such-flag", "(see vdbmarch render --help)"},
                          Case{"info", "input", "(see vdbmarch info --help)"}}) {
        const CliRun r = test::runGuarded(c.args, 30);
        EXPECT_TRUE(refused(r, 2, {c.says, c.help})) << c.args;
        EXPECT_TRUE(r.err.size() > c.help.size() + 1 && r.err.compare(r.err.size() - c.help.size() - 1, c.help.size(), c.help) == 0)
            << "the pointer ends the line: " << r.err;
    }
}

// ---- the memory budget

TEST(CliLimits, HugeResolutionIsRefusedNamingBytesAndBudget) {
    Box box;
    CliRun r = test::runGuarded(box.render("", "out.exr", "65536x65536"), 30);
    // 65536^2 pixels x (16 film + 16 EXR) bytes.
    EXPECT_TRUE(refused(r, 2, {"65536x65536", "137438953472 bytes", "memory budget", "VDBMARCH_MEMORY_BUDGET"}, 5));
    EXPECT_TRUE(test::leftNothingIn(box.dir.path()));

    // The budget is an environment variable: 1 MiB refuses a 256x256 frame with a preview
    // (256^2 x (16 film + max(16 EXR, 15 preview)) = 2097152 bytes) and names the budget.
    r = test::runGuarded(box.render("--preview " + q(box.dir.file("p.png")), "out.exr", "256x256"), 30, 8388608,
                         "VDBMARCH_MEMORY_BUDGET=1M");
    EXPECT_TRUE(refused(r, 2, {"256x256", "2097152 bytes", "1048576 bytes"}));
    r = test::runGuarded(box.render(""), 30, 8388608, "VDBMARCH_MEMORY_BUDGET=lots");
    EXPECT_TRUE(refused(r, 2, {"VDBMARCH_MEMORY_BUDGET", "lots"}));
    r = test::runGuarded(box.render("", "out.exr", "64x64"), 30, 8388608, "VDBMARCH_MEMORY_BUDGET=1M");
    EXPECT_EQ(r.code, 0) << "64x64 needs 131072 bytes: " << r.err;
}

// ---- work caps

TEST(CliLimits, TinyStepsAreRefusedAfterLoadingNamingSamplesAndCap) {
    Box box;
    for (const std::string flag : {"--step", "--shadow-step"})
        for (const char* value : {"1e-6", "1e-300"}) {
            // shadow_step matters only to the lattice estimator (exact walks cells).
            const std::string estimator = flag == "--shadow-step" ? " --shadow-estimator lattice" : "";
            const CliRun r = test::runGuarded(box.render(flag + " " + value + estimator), 30);
            EXPECT_TRUE(refused(r, 2, {flag, "samples per ray", "1048576"}, 5)) << flag << " " << value;
            EXPECT_TRUE(test::leftNothingIn(box.dir.path()));
        }
    // The box's M is 8 voxels a side (diagonal 13.9): step 1e-4 is 1.4e5 samples, allowed.
    const CliRun ok = test::runGuarded("render " + q(box.vdb) + " -o " + q(box.dir.file("fine.exr")) +
                                           " --res 2x2 --step 1e-4",
                                       60);
    EXPECT_EQ(ok.code, 0) << ok.err;
    const CliRun unused = test::runGuarded("render " + q(box.vdb) + " -o " + q(box.dir.file("exact.exr")) +
                                               " --res 2x2 --shadow-step 1e-300",
                                           60);
    EXPECT_EQ(unused.code, 0) << "the exact estimator has no shadow step: " << unused.err;
}

TEST(CliLimits, CameraRaysPerFrameAreCapped) {
    Box box;
    const CliRun r = test::runGuarded("render " + q(box.vdb) + " -o " + q(box.dir.file("o.exr")) + " --spp 1048576", 30);
    EXPECT_TRUE(refused(r, 2, {"640x360", "1048576 spp", "camera rays", "4294967296"}, 5));
    // Many samples on few pixels are fine.
    const CliRun ok = test::runGuarded("render " + q(box.vdb) + " -o " + q(box.dir.file("o.exr")) +
                                           " --res 1x1 --spp 4096",
                                       60);
    EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST(CliLimits, ResultsThatWouldOverflowAreRefusedAndNoNonFinitePixelExitsZero) {
    Box box;
    struct Case {
        std::string flags;
        std::string names;
    };
    for (const Case& c : {Case{"--light 0,1,0,1e308", "irradiance"}, Case{"--background 1e39", "background"},
                          Case{"--light 0,1,0,1e38 --g 0.9", "irradiance"},
                          Case{"--sigma-a 1e308 --sigma-s 1e308", "--sigma-a + --sigma-s"},
                          Case{"--density-scale 1e300", "--density-scale"},
                          Case{"--density-scale 1e300 --sigma-a 0 --sigma-s 0", "--density-scale"}}) {
        const CliRun r = test::runGuarded(box.render(c.flags), 30);
        EXPECT_TRUE(refused(r, 2, {c.names})) << c.flags;
        EXPECT_TRUE(test::leftNothingIn(box.dir.path())) << c.flags;
    }
    // Extreme but representable: these render, and every pixel is finite.
    for (const std::string flags :
         {"--sigma-s 1e308", "--sigma-a 1e308", "--density-scale 1e250", "--light 0,1,0,1e37", "--sigma-s 1e-300",
          "--half --light 0,1,0,1e4"}) {
        const CliRun r = test::runGuarded(box.render(flags), 30);
        if (r.code != 0) {
            EXPECT_TRUE(refused(r, 2, {})) << flags;
            continue;
        }
        const std::vector<float> px = readExr(box.dir.file("out.exr"));
        ASSERT_FALSE(px.empty()) << flags;
        for (float v : px) ASSERT_TRUE(std::isfinite(v)) << flags << ": a non-finite pixel with exit 0";
    }
    fs::remove(box.dir.file("out.exr"));
    // Half floats end at 65504: brighter pixels are refused after the render, not written as Inf.
    const CliRun half = test::runGuarded(box.render("--half --light 0,0,1,1e9 --sigma-s 50"), 30);
    EXPECT_TRUE(refused(half, 2, {"pixel (", "65504", "--half"}));
    EXPECT_TRUE(test::leftNothingIn(box.dir.path()));
}

TEST(CliLimits, MinTransmittanceMustBeBelowOne) {
    Box box;
    for (const char* v : {"1", "2"}) {
        const CliRun r = test::runGuarded(box.render(std::string("--min-transmittance ") + v), 30);
        EXPECT_TRUE(refused(r, 2, {"--min-transmittance", "[0, 1)"})) << v;
    }
}

TEST(CliLimits, ManyThreadsRunQuietly) {
    Box box;
    const CliRun r = test::runGuarded(box.render("--threads 4096"), 60);
    EXPECT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << "nothing on stderr (no TBB warning): " << r.err;
}

// ---- camera and text fields

TEST(CliLimits, DegenerateCamerasAreNamedForWhatTheyAre) {
    Box box;
    struct Case {
        std::string flags;
        std::vector<std::string> says;
    };
    for (const Case& c : {Case{"--fov 1e-300", {"--fov", "smallest field of view"}},
                          Case{"--eye 0,0,1e300", {"--eye", "too far"}},
                          Case{"--lookat 1e200,0,0", {"--lookat", "too far"}},
                          Case{"--eye 0,0,1e300 --lookat 0,0,0", {"--eye", "too far"}}}) {
        const CliRun r = test::runGuarded(box.render(c.flags), 30);
        EXPECT_TRUE(refused(r, 2, c.says)) << c.flags;
        EXPECT_FALSE(contains(r.err, "parallel")) << c.flags << ": " << r.err;
    }
    const CliRun ok = test::runGuarded(box.render("--fov 1e-3"), 30);
    EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST(CliLimits, HugeValuesAreNotEchoedWhole) {
    Box box;
    // 100 KB: close to Linux's limit for one argument (128 KiB).
    const CliRun r = test::runGuarded(box.render("--grid " + std::string(100000, 'g')), 30);
    EXPECT_TRUE(refused(r, 2, {"--grid", "100000 bytes", "1024"}));
    EXPECT_LT(r.err.size(), 400u) << r.err.substr(0, 400);
    const CliRun g = test::runGuarded(box.render("--g " + std::string(100000, '9')), 30);
    EXPECT_TRUE(refused(g, 2, {"--g"}));
    EXPECT_LT(g.err.size(), 400u);
    const CliRun x = test::runGuarded(box.render(std::string(100000, 'z')), 30);  // CLI11: unexpected argument
    EXPECT_TRUE(refused(x, 2, {"zzzz", "--help"}));
    EXPECT_LT(x.err.size(), 400u);
}

// ---- scene-file sources

TEST(CliSceneFile, DevicesFifosAndHugeFilesAreRefusedQuickly) {
    Box box;
    const std::string fifo = box.dir.file("scene.fifo");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const std::string big = box.dir.file("big.json");
    test::writeFile(big, "{\"grid\": \"" + std::string(2 << 20, 'a') + "\"}");
    for (const std::string& scene : {std::string("/dev/zero"), fifo, big, std::string("/dev/null")}) {
        const CliRun r = test::runGuarded(box.render("--scene " + q(scene)), 10, 1048576);
        EXPECT_TRUE(refused(r, 2, {scene}, 5)) << scene;
        EXPECT_LT(r.err.size(), 400u) << scene;
    }
    const CliRun z = test::runGuarded(box.render("--scene /dev/zero"), 10, 1048576);
    EXPECT_TRUE(contains(z.err, "not a regular file")) << z.err;
    const CliRun b = test::runGuarded(box.render("--scene " + q(big)), 10, 1048576);
    EXPECT_TRUE(contains(b.err, "over the limit of 1048576 bytes")) << b.err;
}

TEST(CliSceneFile, DeepNestingNulsAndLongNamesAreRefused) {
    Box box;
    struct Case {
        std::string name, text;
        std::vector<std::string> says;
    };
    const std::string deep(100000, '[');
    for (const Case& c :
         {Case{"deep-field.json", "{\"medium\": {\"g\": " + deep + "}}", {"nested deeper than 16"}},
          Case{"deep-closed.json", "{\"camera\": {\"eye\": " + deep + std::string(100000, ']') + "}}",
           {"nested deeper than 16"}},
          Case{"deep-root.json", deep, {"nested deeper than 16"}},
          Case{"nul.json", "{\"vdb\": \"box.vdb\\u0000.txt\"}", {"vdb", "NUL"}},
          Case{"nul-grid.json", "{\"grid\": \"density\\u0000x\"}", {"grid", "NUL"}},
          Case{"long-grid.json", "{\"grid\": \"" + std::string(1000000, 'g') + "\"}", {"grid", "1000000 bytes"}},
          Case{"lights.json",
               [] {
                   std::string t = "{\"lights\": [";
                   for (int i = 0; i < 2000; ++i) t += std::string(i ? "," : "") + "{}";
                   return t + "]}";
               }(),
           {"2000 lights", "1024"}}}) {
        const std::string path = box.dir.file(c.name);
        test::writeFile(path, c.text);
        const CliRun r = test::runGuarded(box.render("--scene " + q(path)), 10, 1048576);
        EXPECT_TRUE(refused(r, 2, c.says, 5)) << c.name;
        EXPECT_TRUE(contains(r.err, c.name)) << r.err;
        EXPECT_LT(r.err.size(), 400u) << c.name;
    }
}

}  // namespace
