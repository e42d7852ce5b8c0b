// The Debian package of `cpack -G DEB`: its files, its declared dependencies, and the
// binary unpacked from it rendering a preview with the config it carries.
#include <gtest/gtest.h>

#include "cli/PipelineTestSupport.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;
using test::shell;

TEST(Package, CpackMakesADebThatDeclaresItsLibrariesAndCarriesItsConfig) {
    if (shell("command -v dpkg-deb && command -v dpkg-shlibdeps") != 0) GTEST_SKIP() << "dpkg-dev not installed";
    test::CliScratch dir;
    std::string log;
    ASSERT_EQ(shell("cd " + q(dir.path()) + " && cpack -G DEB --config " + q(VDBMARCH_BUILD_DIR "/CPackConfig.cmake") +
                     " -B " + q(dir.file("pkg")),
                 &log),
              0)
        << log;
    const auto debs = test::filesContaining(dir.file("pkg"), ".deb");
    ASSERT_EQ(debs.size(), 1u) << log;
    EXPECT_TRUE(contains(debs[0], "vdbmarch_" VDBMARCH_VERSION "_amd64.deb")) << debs[0];
    std::string depends, files;
    ASSERT_EQ(shell("dpkg-deb -f " + q(debs[0]) + " Depends", &depends), 0);
    for (const char* lib : {"libopenvdb", "libopenimageio", "libopencolorio", "libtbb", "libc6"})
        EXPECT_TRUE(contains(depends, lib)) << lib << " not in Depends: " << depends;
    ASSERT_EQ(shell("dpkg-deb -c " + q(debs[0]), &files), 0);
    EXPECT_TRUE(contains(files, "./usr/bin/vdbmarch")) << files;
    EXPECT_TRUE(contains(files, "./usr/share/vdbmarch/ocio/config.ocio")) << files;
    EXPECT_TRUE(contains(files, "./usr/share/doc/vdbmarch/pipeline.md")) << files;

    // Unpacked anywhere (as apt would into /), it renders with its own config.
    ASSERT_EQ(shell("dpkg-deb -x " + q(debs[0]) + " " + q(dir.file("root"))), 0);
    test::writeMovingBlob(dir.file("b.vdb"), 1);
    ASSERT_EQ(shell("cd / && env -u OCIO " + q(dir.file("root/usr/bin/vdbmarch")) + " render " + q(dir.file("b.vdb")) +
                     " -o " + q(dir.file("o.exr")) + " --preview " + q(dir.file("o.png")) + " --res 32x18",
                 &log),
              0)
        << log;
    EXPECT_TRUE(std::filesystem::exists(dir.file("o.png")));
}

}  // namespace
}  // namespace vdbmarch
