/// @file Startup_test.cpp
/// What a process start loads: without a preview, vdbmarch maps neither OpenImageIO (and
/// its ~260 libraries) nor OpenColorIO, for --version, info and a farm render alike; a
/// preview loads the preview module; an install without the module still renders EXRs
/// and names the missing module in one line when a preview is asked for. (Times are a
/// benchmark's business: bench/startup.sh.)
#include <gtest/gtest.h>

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

TEST(Startup, NoPreviewNoImageLibraries) {
    test::CliScratch dir;
    test::writeMovingBlob(dir.file("b.vdb"), 1);
    const std::string render = "render " + q(dir.file("b.vdb")) + " -o " + q(dir.file("o.exr")) + " --res 24x16 ";
    for (const std::string& args : {std::string("--version"), "info " + q(dir.file("b.vdb")),
                                    render + "--progress alfred --log-format json -v"}) {
        int code = -1;
        const std::string log = loadedBy(args, &code);
        EXPECT_EQ(code, 0) << args;
        EXPECT_TRUE(contains(log, "libopenvdb") || args == "--version") << args << ": the check sees the loads";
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
    std::string log;
    ASSERT_EQ(shell("cmake --install " + q(VDBMARCH_BUILD_DIR) + " --prefix " + q(dir.file("p")), &log), 0) << log;
    ASSERT_TRUE(std::filesystem::exists(dir.file("p/lib/vdbmarch/vdbmarch_preview.so")));
    std::filesystem::remove(dir.file("p/lib/vdbmarch/vdbmarch_preview.so"));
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

}  // namespace
}  // namespace vdbmarch
