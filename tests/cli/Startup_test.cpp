/// @file Startup_test.cpp
/// What a process start loads: without a preview, vdbmarch maps neither OpenImageIO (and
/// its ~260 libraries) nor OpenColorIO, for --version, info and a farm render alike; a
/// preview loads the preview module; --version, flag errors and info load no OpenVDB, a
/// render loads it with the volume module; an install without the preview
/// module still renders EXRs, one without the volume module still answers info, and each
/// names the missing module in one line when it is needed. (Times are a benchmark's
/// business: bench/startup.sh.)
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli/PipelineTestSupport.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;
using test::shell;

/// The shared objects the dynamic loader opened for `args`, as LD_DEBUG=files lists them.
std::string loadedBy(const std::string& args, int* code = nullptr) {
    std::string log;
    const int rc = shell("LD_DEBUG=files " + q(VDBMARCH_BINARY) + " " + args + " 2>&1 >/dev/null", &log);
    if (code) *code = rc;
    return log;
}

/// An install of the build under dir/p without lib/vdbmarch/`module`.
void installWithout(const test::CliScratch& dir, const std::string& module) {
    std::string log;
    ASSERT_EQ(shell("cmake --install " + q(VDBMARCH_BUILD_DIR) + " --prefix " + q(dir.file("p")), &log), 0) << log;
    ASSERT_TRUE(std::filesystem::exists(dir.file("p/lib/vdbmarch/" + module)));
    std::filesystem::remove(dir.file("p/lib/vdbmarch/" + module));
}

TEST(Startup, NoPreviewNoImageLibraries) {
    test::CliScratch dir;
    test::writeMovingBlob(dir.file("b.vdb"), 1);
    const std::string render = "render " + q(dir.file("b.vdb")) + " -o " + q(dir.file("o.exr")) + " --res 24x16 ";
    for (const std::string& args : {std::string("--version"), "info " + q(dir.file("b.vdb")),
                                    render + "--progress alfred --log-format json -v"}) {
        int code = -1;
        const std::string log = loadedBy(args, &code);
        EXPECT_EQ(code, 0) << args;
        EXPECT_TRUE(contains(log, "libtbb")) << args << ": the check sees the loads";
        const bool renders = args.rfind("render", 0) == 0;
        EXPECT_EQ(contains(log, "libopenvdb"), renders) << args;
        EXPECT_EQ(contains(log, "vdbmarch_volume.so"), renders) << args;
        EXPECT_FALSE(contains(log, "libOpenImageIO")) << args;
        EXPECT_FALSE(contains(log, "libOpenColorIO")) << args;
        EXPECT_FALSE(contains(log, "vdbmarch_preview")) << args;
    }
    int code = -1;
    const std::string log = loadedBy(render + "--preview " + q(dir.file("o.png")), &code);
    EXPECT_EQ(code, 0);
    EXPECT_TRUE(contains(log, "vdbmarch_preview.so")) << "a preview loads the module";
    EXPECT_TRUE(contains(log, "libOpenImageIO"));
}

TEST(Startup, WithoutThePreviewModuleEXRsStillRenderAndAPreviewSaysWhatIsMissing) {
    test::CliScratch dir;
    installWithout(dir, "vdbmarch_preview.so");
    if (HasFatalFailure()) return;
    std::string log;
    test::writeMovingBlob(dir.file("b.vdb"), 1);
    const std::string run = "env -u OCIO " + q(dir.file("p/bin/vdbmarch")) + " render " + q(dir.file("b.vdb")) +
                            " --res 24x16 -o ";
    EXPECT_EQ(shell(run + q(dir.file("o.exr")), &log), 0) << log;
    EXPECT_TRUE(std::filesystem::exists(dir.file("o.exr")));
    EXPECT_EQ(shell(run + q(dir.file("p.exr")) + " --preview " + q(dir.file("p.png")) + " 2>&1", &log), 1) << log;
    EXPECT_TRUE(test::isOneErrorLine(log)) << log;
    EXPECT_TRUE(contains(log, "preview module is not beside the executable")) << log;
    EXPECT_EQ(shell(run + q(dir.file("p.exr")) + " --view Raw 2>&1", &log), 1) << log;
    EXPECT_TRUE(test::isOneErrorLine(log)) << log;
    EXPECT_TRUE(contains(log, "preview module is not beside the executable")) << log;
    EXPECT_FALSE(std::filesystem::exists(dir.file("p.exr")));
}

TEST(Startup, NoOpenVdbForVersionHelpAndUsageErrors) {
    // Help names the colour config, through the preview module (whose OpenImageIO links
    // OpenVDB for its own .vdb reader); it needs no volume module.
    for (const char* args : {"--help", "render --help", "info --help"})
        EXPECT_FALSE(contains(loadedBy(args), "vdbmarch_volume")) << args;
    const std::vector<std::string> runs = {"--version", "render --bogus", "info", "render --res 0x0 a.vdb -o a.exr"};
    for (const std::string& args : runs) {
        const std::string log = loadedBy(args);
        EXPECT_FALSE(contains(log, "libopenvdb")) << args;
        EXPECT_FALSE(contains(log, "vdbmarch_volume")) << args;
    }
}

TEST(Startup, WithoutTheVolumeModuleInfoStillAnswersAndARenderSaysWhatIsMissing) {
    test::CliScratch dir;
    installWithout(dir, "vdbmarch_volume.so");
    if (HasFatalFailure()) return;
    std::string log;
    test::writeMovingBlob(dir.file("b.vdb"), 1);
    const std::string bin = q(dir.file("p/bin/vdbmarch"));
    EXPECT_EQ(shell(bin + " info --json " + q(dir.file("b.vdb")), &log), 0) << log;
    EXPECT_TRUE(contains(log, "\"active_voxels\"")) << log;
    for (const std::string& args : {"render " + q(dir.file("b.vdb")) + " --res 24x16 -o " + q(dir.file("o.exr")),
                                   "info --verify " + q(dir.file("b.vdb"))}) {
        EXPECT_EQ(shell(bin + " " + args + " 2>&1", &log), 1) << args << ": " << log;
        EXPECT_TRUE(test::isOneErrorLine(log)) << log;
        EXPECT_TRUE(contains(log, "volume module is not beside the executable")) << log;
    }
    EXPECT_FALSE(std::filesystem::exists(dir.file("o.exr")));
    EXPECT_TRUE(test::filesContaining(dir.path(), ".vdbmarch-tmp").empty());
}

}  // namespace
}  // namespace vdbmarch
