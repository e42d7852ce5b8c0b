#include "pipeline/io/OutputTestSupport.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>

namespace vdbmarch {
namespace {

using test::ScopedEnv;
using test::ScratchDir;

// A config whose default display shows scene-linear values unencoded, so its preview
// differs from the bundled sRGB one (0.18 -> 46 instead of 118).
const char* kLinearDisplayConfig = R"(ocio_profile_version: 2
roles:
  default: lin
  scene_linear: lin
displays:
  Flat:
    - !<View> {name: Identity, view_transform: none, display_colorspace: flat}
  sRGB:
    - !<View> {name: Standard, view_transform: none, display_colorspace: flat}
view_transforms:
  - !<ViewTransform> {name: none, from_scene_reference: !<MatrixTransform> {}}
display_colorspaces:
  - !<ColorSpace> {name: flat, from_display_reference: !<MatrixTransform> {}}
colorspaces:
  - !<ColorSpace> {name: lin}
)";

// Linear values along one row: black, 18% grey, white, over-white, and 18% grey at
// partial coverage (premultiplied colour must be shown as is, not un-premultiplied).
Image greyRow() {
    Image image(5, 1);
    const float rgb[5] = {0.0f, 0.18f, 1.0f, 4.0f, 0.18f};
    const float alpha[5] = {0.0f, 1.0f, 1.0f, 1.0f, 0.25f};
    for (int i = 0; i < 5; ++i) {
        float* p = image.pixel(i, 0);
        p[0] = p[1] = p[2] = rgb[i];
        p[3] = alpha[i];
    }
    return image;
}

struct Preview8 {
    OIIO::ImageSpec spec;
    std::string format;
    std::vector<unsigned char> bytes;
};

Preview8 readPreview(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw std::runtime_error("cannot reopen " + path + ": " + OIIO::geterror());
    Preview8 p{in->spec(), in->format_name(), {}};
    p.bytes.resize(static_cast<std::size_t>(p.spec.width) * p.spec.height * p.spec.nchannels);
    in->read_image(0, 0, 0, p.spec.nchannels, OIIO::TypeDesc::UINT8, p.bytes.data());
    return p;
}

// Grey pixels only: the R channel of pixel i.
int code(const Preview8& p, int i) { return p.bytes[static_cast<std::size_t>(i) * 3]; }

TEST(Preview, DefaultConfigIsBundledSrgbStandard) {
    ScopedEnv env("OCIO", "");  // empty means unset
    const DisplayConfig dc = resolveDisplayConfig();
    EXPECT_EQ(dc.configPath, VDBMARCH_DEFAULT_OCIO_CONFIG);
    EXPECT_EQ(dc.display, "sRGB");
    EXPECT_EQ(dc.view, "Standard");
    EXPECT_EQ(describeDisplayConfig(), std::string("OCIO ") + OCIO_NAMESPACE::GetVersion() +
                                           " config " VDBMARCH_DEFAULT_OCIO_CONFIG
                                           " display 'sRGB' view 'Standard'");
}

/// What OCIO's own processor makes of `rgb` for `dc`'s display and view, as 8-bit codes.
std::vector<int> ocioCodes(const DisplayConfig& dc, std::vector<float> rgb) {
    namespace OCIO = OCIO_NAMESPACE;
    OCIO::ConstConfigRcPtr config = OCIO::Config::CreateFromFile(dc.configPath.c_str());
    OCIO::DisplayViewTransformRcPtr t = OCIO::DisplayViewTransform::Create();
    t->setSrc(OCIO::ROLE_SCENE_LINEAR);
    t->setDisplay(dc.display.c_str());
    t->setView(dc.view.c_str());
    OCIO::ConstCPUProcessorRcPtr cpu = config->getProcessor(t)->getDefaultCPUProcessor();
    std::vector<int> out;
    for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
        cpu->applyRGB(&rgb[i]);
        for (int c = 0; c < 3; ++c) out.push_back(int(std::lround(std::clamp(rgb[i + c], 0.0f, 1.0f) * 255.0f)));
    }
    return out;
}

// A coloured row against OCIO's own processor, applied here pixel by pixel to the same
// linear RGB: channel order, the display/view chosen, clipping and rounding all show.
// Also against the sRGB formula itself (the bundled config's Standard view) within the
// one code value OCIO's fast pow may differ by.
TEST(Preview, ColouredRowEqualsOcioProcessorAndTheSrgbCurve) {
    ScopedEnv env("OCIO", std::nullopt);
    ScratchDir dir;
    const float rgb[6][3] = {{0.8f, 0.05f, 0.01f}, {0.02f, 0.6f, 0.2f}, {0.1f, 0.2f, 0.9f},
                             {1.7f, 0.3f, 0.0f},   {0.001f, 0.004f, 0.5f}, {0.33f, 0.66f, 0.99f}};
    Image image(6, 1);
    for (int i = 0; i < 6; ++i) {
        float* p = image.pixel(i, 0);
        for (int c = 0; c < 3; ++c) p[c] = rgb[i][c];
        p[3] = 1.0f;
    }
    const DisplayConfig dc = resolveDisplayConfig();
    const std::string path = dir.file("colour.png");
    writePreview(path, image, dc);
    const Preview8 got = readPreview(path);
    ASSERT_EQ(got.bytes.size(), 18u);

    const std::vector<int> want = ocioCodes(dc, std::vector<float>(&rgb[0][0], &rgb[0][0] + 18));
    for (int i = 0; i < 6; ++i) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(int(got.bytes[std::size_t(i) * 3 + c]), want[std::size_t(i) * 3 + c]) << "pixel " << i << " channel " << c;
            const double v = std::clamp(double(rgb[i][c]), 0.0, 1.0);
            const double srgb = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
            EXPECT_NEAR(int(got.bytes[std::size_t(i) * 3 + c]), srgb * 255, 1.01) << "pixel " << i << " channel " << c;
        }
    }
}

// --exposure: the view sees the linear values times 2^stops (OCIO applied here to the
// scaled values); the image itself is not changed.
TEST(Preview, ExposureScalesWhatTheViewSees) {
    ScopedEnv env("OCIO", std::nullopt);
    ScratchDir dir;
    const std::vector<float> rgb = {0.02f, 0.05f, 0.1f, 0.18f, 0.3f, 0.45f, 0.6f, 0.01f, 0.2f};
    Image image(3, 1);
    for (int i = 0; i < 3; ++i) {
        for (int c = 0; c < 3; ++c) image.pixel(i, 0)[c] = rgb[std::size_t(i) * 3 + c];
        image.pixel(i, 0)[3] = 1;
    }
    const Image before = image;
    for (const double stops : {1.0, -2.0, 0.5}) {
        DisplayChoice choice;
        choice.exposure = stops;
        const DisplayConfig dc = resolveDisplayConfig(choice);
        EXPECT_EQ(dc.exposure, stops);
        writePreview(dir.file("e.png"), image, dc);
        std::vector<float> scaled = rgb;
        for (float& v : scaled) v = float(std::exp2(stops)) * v;
        const Preview8 got = readPreview(dir.file("e.png"));
        const std::vector<int> want = ocioCodes(dc, scaled);
        for (std::size_t k = 0; k < want.size(); ++k) EXPECT_EQ(int(got.bytes[k]), want[k]) << stops << " " << k;
    }
    EXPECT_EQ(image.values, before.values);
}

// The bundled filmic view: OCIO's ACES 1.0 SDR-video output transform. Highlights roll
// off (display white lands at 207, 4× white at 244, where the Standard view clips both at
// 255; only about 16× white reaches 255), mid grey lands where ACES puts it (0.18 at
// about 10 % of display luminance: sRGB code 91), and the codes are OCIO's own.
TEST(Preview, TheAcesViewRollsHighlightsOff) {
    ScopedEnv env("OCIO", std::nullopt);
    ScratchDir dir;
    const std::vector<float> ramp = {0.18f, 1.0f, 4.0f};
    Image image(int(ramp.size()), 1);
    std::vector<float> rgb;
    for (std::size_t i = 0; i < ramp.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            image.pixel(int(i), 0)[c] = ramp[i];
            rgb.push_back(ramp[i]);
        }
        image.pixel(int(i), 0)[3] = 1;
    }
    DisplayChoice choice;
    choice.view = "ACES 1.0 SDR-video";
    const DisplayConfig dc = resolveDisplayConfig(choice);
    writePreview(dir.file("aces.png"), image, dc);
    const Preview8 got = readPreview(dir.file("aces.png"));
    const std::vector<int> want = ocioCodes(dc, rgb);
    for (std::size_t k = 0; k < want.size(); ++k) EXPECT_EQ(int(got.bytes[k]), want[k]) << k;
    EXPECT_NEAR(code(got, 0), 90, 10) << "mid grey";
    EXPECT_LT(code(got, 1), 230) << "display white is rolled off (the Standard view: 255)";
    EXPECT_LT(code(got, 2), 255) << "4x display white is not clipped yet";
    for (int i = 1; i < 3; ++i) EXPECT_GT(code(got, i), code(got, i - 1)) << "brighter stays brighter at " << i;
}

TEST(Preview, SrgbCodeValuesPremultipliedAndNoAlpha) {
    ScopedEnv env("OCIO", std::nullopt);
    ScratchDir dir;
    const std::string path = dir.file("preview.png");
    writePreview(path, greyRow(), resolveDisplayConfig());
    const Preview8 p = readPreview(path);
    EXPECT_EQ(p.format, "png");
    EXPECT_EQ(p.spec.nchannels, 3);
    EXPECT_EQ(p.spec.format, OIIO::TypeDesc::UINT8);
    ASSERT_EQ(p.bytes.size(), 15u);
    EXPECT_EQ(code(p, 0), 0);
    // sRGB(0.18) = 1.055 * 0.18^(1/2.4) - 0.055 = 0.4614 -> 117.7; ±1 allows for OCIO's
    // fast pow approximation in its CPU path.
    EXPECT_NEAR(code(p, 1), 118, 1);
    EXPECT_EQ(code(p, 2), 255);
    EXPECT_EQ(code(p, 3), 255);  // clipped, not wrapped
    EXPECT_EQ(code(p, 4), code(p, 1)) << "alpha must not change the displayed colour";
    for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(p.bytes[i * 3 + 1], p.bytes[i * 3]) << i;
        EXPECT_EQ(p.bytes[i * 3 + 2], p.bytes[i * 3]) << i;
    }
}

TEST(Preview, ViewSelectsTheTransform) {
    ScratchDir dir;
    const std::string path = dir.file("raw.png");
    writePreview(path, greyRow(), DisplayConfig{VDBMARCH_DEFAULT_OCIO_CONFIG, "sRGB", "Raw"});
    const Preview8 p = readPreview(path);
    EXPECT_EQ(code(p, 1), 46);  // 0.18 * 255 = 45.9, untransformed
}

TEST(Preview, OcioEnvironmentVariableIsHonoured) {
    ScratchDir dir;
    const std::string config = dir.file("flat.ocio");
    test::writeText(config, kLinearDisplayConfig);
    ScopedEnv env("OCIO", config);
    const DisplayConfig dc = resolveDisplayConfig();
    EXPECT_EQ(dc.configPath, config);
    EXPECT_EQ(dc.display, "Flat");
    EXPECT_EQ(dc.view, "Identity");
    EXPECT_NE(describeDisplayConfig().find("display 'Flat' view 'Identity'"), std::string::npos);

    const std::string path = dir.file("flat.png");
    writePreview(path, greyRow(), dc);
    EXPECT_EQ(code(readPreview(path), 1), 46);
}

TEST(Preview, JpegAndTiffByExtension) {
    ScopedEnv env("OCIO", std::nullopt);
    ScratchDir dir;
    const DisplayConfig dc = resolveDisplayConfig();
    for (const auto& [name, format] : {std::pair{"p.jpg", "jpeg"}, std::pair{"p.tif", "tiff"}}) {
        writePreview(dir.file(name), greyRow(), dc);
        const Preview8 p = readPreview(dir.file(name));
        EXPECT_EQ(p.format, format);
        EXPECT_EQ(p.spec.nchannels, 3) << name;
    }
}

TEST(Preview, BadConfigIsOneLineErrorAndDescribeStillAnswers) {
    ScratchDir dir;
    const std::string config = dir.file("broken.ocio");
    test::writeText(config, "ocio_profile_version: 2\nroles: [\n");
    ScopedEnv env("OCIO", config);
    try {
        resolveDisplayConfig();
        FAIL() << "loaded a broken config";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage) << "$OCIO is the user's setting, like --ocio";
        EXPECT_NE(std::string(e.what()).find(config), std::string::npos) << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
    std::string line;
    EXPECT_NO_THROW(line = describeDisplayConfig());
    EXPECT_NE(line.find("unusable"), std::string::npos) << line;
    EXPECT_EQ(line.find('\n'), std::string::npos) << line;
}

TEST(Preview, UnwritablePathIsOutputError) {
    ScratchDir dir;
    const DisplayConfig dc{VDBMARCH_DEFAULT_OCIO_CONFIG, "sRGB", "Standard"};
    try {
        writePreview(dir.file("missing/p.png"), greyRow(), dc);
        FAIL() << "wrote into a missing folder";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Output) << e.what();
    }
}

}  // namespace
}  // namespace vdbmarch

namespace vdbmarch {
namespace {

/// @brief What writePreview of a noisy 256² image gives in a forked child under a 4 KiB
/// file-size limit with SIGXFSZ at its default action, as in a batch job, after
/// installFileSizeLimitHandler() as main() calls it: the child's exit code (the error's
/// kind, 0 for none), or 128 + the signal that killed it.
int previewUnderFileSizeLimit(const std::string& path) {
    Image image(256, 256);
    std::uint32_t state = 12345;
    for (int j = 0; j < 256; ++j)
        for (int i = 0; i < 256; ++i) {
            float* p = image.pixel(i, j);
            for (int c = 0; c < 3; ++c) {
                state = state * 1664525u + 1013904223u;  // noise: nothing for PNG's deflate to squeeze
                p[c] = float(state >> 8) / float(1u << 24);
            }
            p[3] = 1;
        }
    const DisplayConfig config = resolveDisplayConfig();
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::signal(SIGXFSZ, SIG_DFL);
        const rlimit limit{4096, 4096};
        ::setrlimit(RLIMIT_FSIZE, &limit);
        installFileSizeLimitHandler();
        int code = 0;
        try {
            writePreview(path, image, config);
        } catch (const Error& e) {
            code = int(e.kind());
        } catch (...) {
            code = 99;
        }
        ::_exit(code);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(Preview, AFileSizeLimitIsAnOutputErrorNotDeathBySignal) {
    ScratchDir dir;
    for (const std::string name : {"p.png", "p.tif", "p.jpg"})
        EXPECT_EQ(previewUnderFileSizeLimit(dir.file(name)), int(ErrorKind::Output)) << name;
}

}  // namespace
}  // namespace vdbmarch
