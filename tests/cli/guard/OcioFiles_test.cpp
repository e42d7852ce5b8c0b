/// @file OcioFiles_test.cpp
/// The files an OCIO config names (issue #23 item 3) pass the file guard before OCIO
/// opens them, and the display processor is built before the volume is read: a LUT that
/// is a FIFO, a link to /dev/zero, missing or unreadable as a LUT is one line, exit 2,
/// naming the setting and the file, before any work; a good LUT is applied (a constant
/// LUT gives its value in every preview pixel).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <string>
#include <vector>

#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

using test::CliRun;
using test::q;

/// A config whose one view reads `lut.spi1d` beside it.
struct LutConfig : test::GuardBox {
    std::string config = dir.file("lut.ocio"), lut = dir.file("lut.spi1d");
    LutConfig() {
        test::writeFile(config, R"(ocio_profile_version: 2
search_path: .
roles:
  default: linear
  scene_linear: linear
displays:
  sRGB:
    - !<View> {name: Graded, colorspace: graded}
active_displays: [sRGB]
active_views: [Graded]
colorspaces:
  - !<ColorSpace>
    name: linear
  - !<ColorSpace>
    name: graded
    from_scene_reference: !<FileTransform> {src: lut.spi1d, interpolation: linear}
  - !<ColorSpace>
    name: unused
    from_scene_reference: !<FileTransform> {src: not_there.spi1d, interpolation: linear}
)");
    }
    /// A render whose volume would take many seconds: a refusal must come first.
    CliRun run(const std::string& env = "", const std::string& ocio = "--ocio lut.ocio") const {
        return test::runIn(dir.path(), render("-o o.exr --preview o.png -v " + ocio, "3000x3000"), 65536, 120, env);
    }
};

/// The one error line names `what`, and no volume was read (-v prints "loaded grid").
::testing::AssertionResult refusedEarly(const CliRun& r, const std::vector<std::string>& what) {
    if (auto ok = test::refusedWith(r, 2, what, 10); !ok) return ok;
    if (test::contains(r.err, "loaded grid")) return ::testing::AssertionFailure() << "the volume was read: " << r.err;
    return ::testing::AssertionSuccess();
}

TEST(OcioFiles, AHostileLutIsRefusedBeforeTheVolumeIsRead) {
    LutConfig c;
    ASSERT_EQ(::mkfifo(c.lut.c_str(), 0644), 0);
    EXPECT_TRUE(refusedEarly(c.run(), {"--ocio", "lut.spi1d", "FIFO"}));
    ::unlink(c.lut.c_str());
    ASSERT_EQ(::symlink("/dev/zero", c.lut.c_str()), 0);
    EXPECT_TRUE(refusedEarly(c.run(), {"--ocio", "lut.spi1d", "character device"}));
    // The same through $OCIO, which names the variable.
    EXPECT_TRUE(refusedEarly(c.run("OCIO=lut.ocio", ""), {"$OCIO", "lut.spi1d", "character device"}));
    ::unlink(c.lut.c_str());
    EXPECT_TRUE(refusedEarly(c.run(), {"--ocio", "lut.spi1d", "could not be located"}));
    test::writeFile(c.lut, "not a LUT");
    EXPECT_TRUE(refusedEarly(c.run(), {"--ocio", "lut.spi1d", "could not be loaded"}));
    EXPECT_TRUE(test::leftNothingIn(c.dir.path()));
}

TEST(OcioFiles, AGoodLutIsAppliedToThePreview) {
    LutConfig c;
    // Every input maps to 0.5: 128 in 8 bits (0.5 · 255 rounded), whatever the pixel.
    test::writeFile(c.lut, "Version 1\nFrom 0 1\nLength 2\nComponents 1\n{\n0.5\n0.5\n}\n");
    // A broken LUT of a colour space the view never uses blocks nothing: only a FIFO or a
    // device anywhere in the config is refused up front.
    test::writeFile(c.dir.file("not_there.spi1d"), "not a LUT");
    const CliRun r = test::runIn(c.dir.path(), c.render("-o o.exr --preview o.png --ocio lut.ocio"));
    ASSERT_EQ(r.code, 0) << r.err;
    auto in = OIIO::ImageInput::open(c.dir.file("o.png"));
    ASSERT_TRUE(in);
    const OIIO::ImageSpec spec = in->spec();
    std::vector<unsigned char> px(std::size_t(spec.width) * spec.height * spec.nchannels);
    ASSERT_TRUE(in->read_image(0, 0, 0, -1, OIIO::TypeDesc::UINT8, px.data()));
    for (unsigned char v : px) ASSERT_EQ(v, 128);
}

}  // namespace
}  // namespace vdbmarch
