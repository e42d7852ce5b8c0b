#include "pipeline/io/OutputTestSupport.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/exr/ExrWriter.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>

namespace vdbmarch {
namespace {

using test::ScratchDir;

Image testImage() {
    Image image(5, 3);
    for (std::size_t i = 0; i < image.values.size(); ++i) {
        // Distinct, non-dyadic values spanning [0, 4): any channel or row mix-up shows.
        image.values[i] = static_cast<float>(i) * 0.0671f + 0.001f;
    }
    image.pixel(0, 0)[0] = 1e-3f;  // small and large magnitudes
    image.pixel(4, 2)[2] = 1000.25f;
    return image;
}

ExrMetadata testMetadata() {
    ExrMetadata m;
    m.sceneJson = "{\n  \"vdb\": \"/abs/cloud.vdb\",\n  \"name\": \"caf\xc3\xa9 \\\"q\\\"\"\n}";
    for (int i = 0; i < 16; ++i) {
        m.worldToCamera[i] = 0.5f * static_cast<float>(i) - 3.0f;
        m.worldToNDC[i] = 1.0f / static_cast<float>(i + 3);
    }
    m.renderSeconds = 12.375;
    return m;
}

struct ReadBack {
    OIIO::ImageSpec spec;
    std::vector<float> pixels;
};

ReadBack readBack(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw std::runtime_error("cannot reopen " + path + ": " + OIIO::geterror());
    ReadBack r{in->spec(), {}};
    r.pixels.resize(static_cast<std::size_t>(r.spec.width) * r.spec.height * r.spec.nchannels);
    if (!in->read_image(0, 0, 0, r.spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data())) {
        throw std::runtime_error("cannot read " + path + ": " + in->geterror());
    }
    return r;
}

// The raw OpenEXR header (name -> {type, bytes}), parsed independently of OIIO so the
// test sees the attribute names and types other EXR readers will see.
std::map<std::string, std::pair<std::string, std::string>> rawExrHeader(const std::string& path) {
    const std::string d = test::readText(path);
    std::map<std::string, std::pair<std::string, std::string>> attrs;
    if (d.size() < 8 || d.compare(0, 4, "\x76\x2f\x31\x01") != 0) return attrs;
    std::size_t i = 8;
    while (i < d.size() && d[i] != '\0') {
        const std::size_t nameEnd = d.find('\0', i);
        const std::size_t typeEnd = d.find('\0', nameEnd + 1);
        if (typeEnd == std::string::npos || typeEnd + 5 > d.size()) break;
        std::int32_t size = 0;
        std::memcpy(&size, d.data() + typeEnd + 1, 4);  // little-endian on every CI host
        attrs[d.substr(i, nameEnd - i)] = {d.substr(nameEnd + 1, typeEnd - nameEnd - 1),
                                           d.substr(typeEnd + 5, size)};
        i = typeEnd + 5 + size;
    }
    return attrs;
}

template <typename T, std::size_t N>
std::array<T, N> fromBytes(const std::string& bytes) {
    std::array<T, N> v{};
    if (bytes.size() == sizeof(v)) std::memcpy(v.data(), bytes.data(), sizeof(v));
    return v;
}

void expectMetadata(const OIIO::ImageSpec& spec, const ExrMetadata& m) {
    EXPECT_EQ(spec.get_string_attribute("Software"), "vdbmarch " VDBMARCH_VERSION);
    EXPECT_EQ(spec.get_string_attribute("vdbmarch:scene"), m.sceneJson);
    const OIIO::ParamValue* seconds = spec.find_attribute("vdbmarch:renderSeconds", OIIO::TypeFloat);
    ASSERT_NE(seconds, nullptr);
    EXPECT_EQ(seconds->get_float(), 12.375f);  // exactly representable
    for (const char* name : {"worldToCamera", "worldToNDC"}) {
        const OIIO::ParamValue* p = spec.find_attribute(name, OIIO::TypeMatrix44);
        ASSERT_NE(p, nullptr) << name;
        const auto& expected = std::string(name) == "worldToCamera" ? m.worldToCamera : m.worldToNDC;
        // ParamValue's get_float* accessors do not index into a matrix aggregate.
        const float* values = static_cast<const float*>(p->data());
        for (int k = 0; k < 16; ++k) EXPECT_EQ(values[k], expected[k]) << name << "[" << k << "]";
    }
    const OIIO::ParamValue* chroma = spec.find_attribute("chromaticities");
    ASSERT_NE(chroma, nullptr);
    ASSERT_EQ(chroma->type(), OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8));
    const float rec709[8] = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};
    for (int k = 0; k < 8; ++k) EXPECT_EQ(chroma->get_float_indexed(k), rec709[k]) << k;
}

TEST(ExrWriter, FloatRoundTripIsExactWithMetadata) {
    ScratchDir dir;
    const std::string path = dir.file("float.exr");
    const Image image = testImage();
    const ExrMetadata meta = testMetadata();
    writeExr(path, image, ExrOptions{false, "piz"}, meta);

    const ReadBack r = readBack(path);
    EXPECT_EQ(r.spec.width, 5);
    EXPECT_EQ(r.spec.height, 3);
    EXPECT_EQ(r.spec.channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_EQ(r.spec.alpha_channel, 3);
    EXPECT_EQ(r.spec.format, OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(r.spec.get_string_attribute("compression"), "piz");
    ASSERT_EQ(r.pixels.size(), image.values.size());
    for (std::size_t i = 0; i < r.pixels.size(); ++i) EXPECT_EQ(r.pixels[i], image.values[i]) << i;
    expectMetadata(r.spec, meta);
}

// Output layers (model.md §9) are channels of the film by name: the writer must store
// each under its own name, of any count, also for a window whose data window is offset
// (the slice origins scale with the channel count). OIIO reads them back by name.
TEST(ExrWriter, NamedChannelsOfAWindowRoundTripByName) {
    ScratchDir dir;
    const std::vector<std::string> names = {"R", "G", "B", "A", "emission.R", "Z"};
    Image image(2, 1, 5, 3, 8, 6, names);
    for (std::size_t i = 0; i < image.values.size(); ++i) image.values[i] = static_cast<float>(i) * 0.25f + 0.5f;
    for (const bool half : {false, true}) {
        const std::string path = dir.file(half ? "layers-half.exr" : "layers.exr");
        writeExr(path, image, ExrOptions{half, "zip"}, testMetadata());
        const ReadBack r = readBack(path);
        EXPECT_EQ(r.spec.x, 2);
        EXPECT_EQ(r.spec.y, 1);
        EXPECT_EQ(r.spec.full_width, 8);
        EXPECT_EQ(r.spec.full_height, 6);
        ASSERT_EQ(r.spec.nchannels, 6);
        for (std::size_t c = 0; c < names.size(); ++c) {
            const int k = r.spec.channelindex(names[c]);
            ASSERT_GE(k, 0) << names[c];
            for (int p = 0; p < 15; ++p) {
                // Multiples of 1/4 up to 22.75 are exact in half as well as float.
                EXPECT_EQ(r.pixels[std::size_t(p) * 6 + std::size_t(k)], image.values[std::size_t(p) * 6 + c])
                    << names[c] << " pixel " << p << (half ? " half" : " float");
            }
        }
    }
}

TEST(ExrWriter, HalfRoundTripWithinHalfPrecision) {
    ScratchDir dir;
    const std::string path = dir.file("half.exr");
    const Image image = testImage();
    writeExr(path, image, ExrOptions{true, "zip"}, testMetadata());

    const ReadBack r = readBack(path);
    EXPECT_EQ(r.spec.format, OIIO::TypeDesc::HALF);
    EXPECT_EQ(r.spec.get_string_attribute("compression"), "zip");
    ASSERT_EQ(r.pixels.size(), image.values.size());
    bool anyInexact = false;
    for (std::size_t i = 0; i < r.pixels.size(); ++i) {
        // Half keeps 11 significant bits; round-to-nearest errs by at most 2^-11 relative
        // for these normal-range values (smallest is 1e-3 > 2^-14).
        EXPECT_NEAR(r.pixels[i], image.values[i], std::fabs(image.values[i]) * 0x1p-11f) << i;
        anyInexact |= r.pixels[i] != image.values[i];
    }
    EXPECT_TRUE(anyInexact) << "pixels came back bit-exact: was half really written?";
    expectMetadata(r.spec, testMetadata());
}

TEST(ExrWriter, RawHeaderUsesOpenExrStandardAttributes) {
    ScratchDir dir;
    const std::string path = dir.file("raw.exr");
    const ExrMetadata meta = testMetadata();
    writeExr(path, testImage(), ExrOptions{}, meta);

    auto h = rawExrHeader(path);
    ASSERT_EQ(h.count("worldToCamera"), 1u);
    ASSERT_EQ(h.count("worldToNDC"), 1u);
    EXPECT_EQ(h.count("worldToScreen"), 0u);
    EXPECT_EQ(h["worldToCamera"].first, "m44f");
    EXPECT_EQ(h["worldToNDC"].first, "m44f");
    EXPECT_EQ((fromBytes<float, 16>(h["worldToCamera"].second)), meta.worldToCamera);
    EXPECT_EQ((fromBytes<float, 16>(h["worldToNDC"].second)), meta.worldToNDC);
    EXPECT_EQ(h["chromaticities"].first, "chromaticities");
    EXPECT_EQ(h["vdbmarch:scene"].first, "string");
    EXPECT_EQ(h["vdbmarch:scene"].second, meta.sceneJson);
    EXPECT_EQ(h["vdbmarch:renderSeconds"].first, "float");
    EXPECT_EQ(h["Software"].second, "vdbmarch " VDBMARCH_VERSION);
    EXPECT_EQ(h["compression"].first, "compression");
    EXPECT_EQ(h["compression"].second, std::string(1, '\3'));  // ZIP_COMPRESSION = 3
}

class ExrCompression : public ::testing::TestWithParam<std::string> {};

TEST_P(ExrCompression, NameIsStoredAndLosslessOnesAreExact) {
    ScratchDir dir;
    const std::string path = dir.file("c.exr");
    const Image image = testImage();
    writeExr(path, image, ExrOptions{false, GetParam()}, testMetadata());
    const ReadBack r = readBack(path);
    EXPECT_EQ(r.spec.get_string_attribute("compression"), GetParam());
    const bool lossless = GetParam() == "none" || GetParam() == "rle" || GetParam() == "zips" ||
                          GetParam() == "zip" || GetParam() == "piz";
    if (lossless) {
        EXPECT_EQ(r.pixels, image.values);
    }
}

INSTANTIATE_TEST_SUITE_P(AllOpenExr, ExrCompression, ::testing::ValuesIn(exrCompressionNames()));

TEST(ExrWriter, UnknownCompressionIsUsageErrorAndWritesNothing) {
    // OIIO itself would silently fall back to zip for an unknown name.
    ScratchDir dir;
    try {
        writeExr(dir.file("x.exr"), testImage(), ExrOptions{false, "zip9"}, testMetadata());
        FAIL() << "accepted compression 'zip9'";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
        EXPECT_NE(std::string(e.what()).find("dwab"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(dir.entries().empty());
}

TEST(ExrWriter, WriteFailuresAreOneLineOutputErrors) {
    ScratchDir dir;
    // A missing folder, and a folder where the file should be.
    for (const std::string& path : {dir.file("missing/x.exr"), dir.path()}) {
        try {
            writeExr(path, testImage(), ExrOptions{}, testMetadata());
            FAIL() << "wrote " << path;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Output) << e.what();
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
            EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace vdbmarch
