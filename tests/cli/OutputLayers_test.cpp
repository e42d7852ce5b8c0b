// --layers through the real binary, read back by OIIO (ImageInput, oiiotool):
// the layers add up to the beauty for every traversal, estimator, cache mode, spp,
// thread count and pixel type; crops, tiles, merge, --skip-existing and replay from the
// header carry them; the header explains them; bad lists are one-line usage errors.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

#include "cli/PipelineTestSupport.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;

/// Every channel of an EXR as float, by name, through OIIO (ImageInput: no image cache,
/// which would keep a file's first version when a test renders it again).
struct Channels {
    OIIO::ImageSpec spec;
    std::vector<float> values;
    explicit Channels(const std::string& path) {
        auto in = OIIO::ImageInput::open(path);
        EXPECT_TRUE(in) << path;
        if (!in) return;
        spec = in->spec();
        values.resize(std::size_t(spec.width) * spec.height * spec.nchannels);
        EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeFloat, values.data())) << in->geterror();
    }
    bool has(const std::string& name) const { return spec.channelindex(name) >= 0; }
    float at(int x, int y, const std::string& name) const {
        const int c = spec.channelindex(name);
        EXPECT_GE(c, 0) << name;
        return c < 0 ? 0.0f : values[(std::size_t(y) * spec.width + x) * spec.nchannels + std::size_t(c)];
    }
    int pixels() const { return spec.width * spec.height; }
};

/// A blob lit by two directional lights and glowing (its density as emission), over a
/// background: every term of the image equation is non-zero somewhere.
struct Scene {
    test::CliScratch dir;
    std::string vdb = dir.file("blob.vdb");
    std::string base;
    Scene() {
        test::writeMovingBlob(vdb, 2);
        base = "render " + q(vdb) +
               " --res 48x28 --light 0.3,0.8,0.52,2,1.5,1 --light -0.9,0.2,-0.4,0.4,0.7,1.2 --background 0.05,0.1,0.2"
               " --emission-grid density --emission-scale 0.3 --sigma-a 0.2 --sigma-s 0.8,1,1.3";
    }
    std::string render(const std::string& out, const std::string& flags) const {
        std::string err;
        EXPECT_EQ(test::runCli(base + " -o " + q(out) + " " + flags, nullptr, &err), 0) << flags << "\n" << err;
        return err;
    }
};

/// The worst relative gaps of scatter − Σ light<N> and RGB − (scatter + emission + background).
struct Gaps {
    double lights = 0, beauty = 0;
};

Gaps gapsOf(const Channels& c, int lights) {
    Gaps g;
    for (int p = 0; p < c.pixels(); ++p) {
        const int x = p % c.spec.width, y = p / c.spec.width;
        for (const char* ch : {"R", "G", "B"}) {
            const auto v = [&](const std::string& layer) { return double(c.at(x, y, layer + "." + ch)); };
            double sum = 0;
            for (int l = 0; l < lights; ++l) sum += v("light" + std::to_string(l));
            const double beauty = c.at(x, y, ch), rebuilt = v("scatter") + v("emission") + v("background");
            g.lights = std::max(g.lights, std::abs(v("scatter") - sum) / std::max(v("scatter"), 1e-4));
            g.beauty = std::max(g.beauty, std::abs(beauty - rebuilt) / std::max(beauty, 1e-4));
        }
    }
    return g;
}

TEST(OutputLayers, AddUpToTheBeautyForEveryWayOfRendering) {
    Scene s;
    for (const char* flags : {"", "--traversal dda", "--shadow-estimator lattice --light-cache off", "--light-cache on",
                              "--light-cache off --spp 4", "--threads 1 --seed 7", "--half", "--crop 5,3,40,25"}) {
        const std::string out = s.dir.file("o.exr");
        s.render(out, std::string("--layers all ") + flags);
        const Channels c(out);
        for (const char* layer : {"scatter.R", "light0.G", "light1.B", "emission.R", "background.G", "transmittance.B", "Z"})
            EXPECT_TRUE(c.has(layer)) << layer << " " << flags;
        const Gaps g = gapsOf(c, 2);
        // Float rounding of a few values (half: 2^-11 relative per value).
        const double bound = contains(flags, "--half") ? 3e-3 : 2e-6;
        std::printf("%-45s worst scatter gap %.2e, beauty gap %.2e\n", flags, g.lights, g.beauty);
        EXPECT_LT(g.lights, bound) << flags;
        EXPECT_LT(g.beauty, bound) << flags;
        // The film's A and the layers' T agree: A = 1 over a background.
        double transmitted = 0;
        for (int p = 0; p < c.pixels(); ++p) {
            EXPECT_EQ(c.at(p % c.spec.width, p / c.spec.width, "A"), 1.0f);
            transmitted += c.at(p % c.spec.width, p / c.spec.width, "transmittance.G");
        }
        EXPECT_LT(transmitted, 0.95 * c.pixels()) << "the blob covers some of the frame";
    }
}

TEST(OutputLayers, TheBeautyIsTheSameFileWithOrWithoutThem) {
    Scene s;
    const std::string plain = s.dir.file("plain.exr"), layered = s.dir.file("layered.exr");
    const std::string prePlain = s.dir.file("plain.png"), preLayered = s.dir.file("layered.png");
    s.render(plain, "--preview " + q(prePlain));
    s.render(layered, "--layers all --preview " + q(preLayered));
    const Channels a(plain), b(layered);
    for (int p = 0; p < a.pixels(); ++p)
        for (const char* ch : {"R", "G", "B", "A"})
            ASSERT_EQ(a.at(p % 48, p / 48, ch), b.at(p % 48, p / 48, ch)) << p << ch;
    EXPECT_EQ(test::readFile(prePlain), test::readFile(preLayered)) << "the preview stays the beauty";
}

TEST(OutputLayers, HeaderSaysWhatEachHoldsAndZStaysFloat) {
    Scene s;
    const std::string out = s.dir.file("o.exr");
    s.render(out, "--layers light1,Z,scatter,light1 --half");
    auto in = OIIO::ImageInput::open(out);
    ASSERT_TRUE(in);
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.get_string_attribute("vdbmarch:layers"), "scatter light1 Z");
    EXPECT_TRUE(contains(spec.get_string_attribute("vdbmarch:layer.light1"), "directional light 1"));
    EXPECT_TRUE(contains(spec.get_string_attribute("vdbmarch:layer.Z"), "distance along the camera ray"));
    EXPECT_EQ(spec.nchannels, 4 + 3 + 3 + 1);
    for (int c = 0; c < spec.nchannels; ++c)
        EXPECT_EQ(spec.channelformat(c), spec.channelnames[std::size_t(c)] == "Z" ? OIIO::TypeFloat : OIIO::TypeHalf)
            << spec.channelnames[std::size_t(c)];
    EXPECT_FALSE(Channels(out).has("light0.R"));
}

// docs/compositing.md's commands: oiiotool takes the layers apart and adds them back up.
TEST(OutputLayers, OiiotoolRebuildsTheBeautyFromThem) {
    Scene s;
    const std::string out = s.dir.file("o.exr"), rebuilt = s.dir.file("rebuilt.exr");
    s.render(out, "--layers scatter,emission,background");
    std::string listing;
    ASSERT_EQ(test::shell("oiiotool --info -v " + q(out), &listing), 0);
    EXPECT_TRUE(contains(listing, "scatter.R")) << listing;
    const std::string cmd =
        "oiiotool " + q(out) + " --ch scatter.R,scatter.G,scatter.B " + q(out) + " --ch emission.R,emission.G,emission.B --add " +
        q(out) + " --ch background.R,background.G,background.B --add --chnames R,G,B -o " + q(rebuilt);
    ASSERT_EQ(test::shell(cmd), 0) << cmd;
    // OIIO's ImageBuf reads every channel of the file, by the names the header lists.
    OIIO::ImageBuf buf(out);
    ASSERT_TRUE(buf.read(0, 0, true, OIIO::TypeFloat)) << buf.geterror();
    EXPECT_EQ(buf.nchannels(), 4 + 9);
    for (const char* name : {"R", "G", "B", "A", "scatter.R", "scatter.G", "scatter.B", "emission.R", "emission.G",
                             "emission.B", "background.R", "background.G", "background.B"})
        EXPECT_GE(buf.spec().channelindex(name), 0) << name;
    const Channels a(out), b(rebuilt);
    double worst = 0;
    for (int p = 0; p < a.pixels(); ++p)
        for (const char* ch : {"R", "G", "B"})
            worst = std::max(worst, double(std::abs(a.at(p % 48, p / 48, ch) - b.at(p % 48, p / 48, ch))) /
                                        std::max(double(a.at(p % 48, p / 48, ch)), 1e-4));
    EXPECT_LT(worst, 2e-6);
}

/// The bytes of every channel of an EXR, as stored, via OIIO.
std::vector<unsigned char> rawOf(const std::string& path, OIIO::ImageSpec* specOut = nullptr) {
    auto in = OIIO::ImageInput::open(path);
    EXPECT_TRUE(in) << path;
    if (!in) return {};
    std::vector<unsigned char> px(in->spec().image_bytes(true));
    EXPECT_TRUE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeUnknown, px.data()));
    if (specOut) *specOut = in->spec();
    return px;
}

TEST(OutputLayers, TilesMergeAndReplayFromTheHeaderKeepThem) {
    Scene s;
    const std::string full = s.dir.file("full.exr"), t0 = s.dir.file("t0.exr"), t1 = s.dir.file("t1.exr"),
                      merged = s.dir.file("merged.exr"), replay = s.dir.file("replay.exr");
    const std::string layers = "--layers all --half --spp 2";
    s.render(full, layers);
    s.render(t0, layers + " --tile 0/2");
    s.render(t1, layers + " --tile 1/2");
    ASSERT_EQ(test::runCli("merge " + q(t0) + " " + q(t1) + " -o " + q(merged)), 0);
    EXPECT_EQ(rawOf(merged), rawOf(full));
    // Replay: the header's scene, and its layer list as --layers.
    OIIO::ImageSpec spec;
    rawOf(full, &spec);
    std::string list = spec.get_string_attribute("vdbmarch:layers");
    std::replace(list.begin(), list.end(), ' ', ',');
    test::writeFile(s.dir.file("scene.json"), spec.get_string_attribute("vdbmarch:scene"));
    ASSERT_EQ(test::runCli("render --scene " + q(s.dir.file("scene.json")) + " --half --layers " + list + " -o " + q(replay)),
              0);
    EXPECT_EQ(rawOf(replay), rawOf(full));
}

TEST(OutputLayers, SkipExistingRendersAgainWhenTheLayersDiffer) {
    Scene s;
    const std::string out = s.dir.file("o.exr");
    s.render(out, "");
    EXPECT_FALSE(Channels(out).has("Z"));
    const std::string again = s.render(out, "--layers Z --skip-existing -v");
    EXPECT_FALSE(contains(again, "skipped")) << again;
    EXPECT_TRUE(Channels(out).has("Z"));
    const std::string third = s.render(out, "--layers Z --skip-existing -v");
    EXPECT_TRUE(contains(third, "skipped")) << third;
}

TEST(OutputLayers, AnEmptyGridIsBackgroundInEveryLayer) {
    test::CliScratch dir;
    const std::string vdb = dir.file("empty.vdb"), out = dir.file("o.exr");
    test::writeGridFile(vdb, test::makeEmptyDensity());
    std::string err;
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 8x6 --background 0.25 --layers all -o " + q(out), nullptr, &err), 0)
        << err;
    const Channels c(out);
    for (int p = 0; p < c.pixels(); ++p) {
        EXPECT_EQ(c.at(p % 8, p / 8, "background.G"), 0.25f);
        EXPECT_EQ(c.at(p % 8, p / 8, "transmittance.R"), 1.0f);
        EXPECT_EQ(c.at(p % 8, p / 8, "scatter.B"), 0.0f);
        EXPECT_EQ(c.at(p % 8, p / 8, "light0.R"), 0.0f);
        EXPECT_EQ(c.at(p % 8, p / 8, "Z"), FLT_MAX);
    }
}

// The film grows by the layers' channels, and the budget check before loading counts them
// (it counts the whole frame: a crop keeps the test's render small).
TEST(OutputLayers, CountAgainstTheMemoryBudget) {
    Scene s;
    std::string base = s.base;
    base.replace(base.find("--res 48x28"), 11, "--res 1000x1000 --crop 0,0,8,8");
    const std::string run = "VDBMARCH_MEMORY_BUDGET=100M " + std::string(VDBMARCH_BINARY) + " " + base + " -o " +
                            q(s.dir.file("big.exr"));
    std::string said;
    // The beauty: 4 floats of film and 4 of EXR buffer a pixel, 32 MB.
    EXPECT_EQ(test::shell(run, &said), 0) << said;
    // Every layer of two lights: 4 + 6 × 3 + 1 = 23 channels, 184 MB.
    EXPECT_EQ(test::shell(run + " --layers all", &said), 2);
    EXPECT_TRUE(contains(said, "23 channels")) << said;
    EXPECT_TRUE(test::isOneErrorLine(said)) << said;
}

TEST(OutputLayers, BadListsAreOneLineUsageErrors) {
    Scene s;
    struct Bad {
        const char* layers;
        const char* says;
    };
    for (const Bad& b : {Bad{"light2", "the scene has 2 lights, light0 to light1"},
                         Bad{"scater", "did you mean 'scatter'"}, Bad{"z", "did you mean 'Z'"},
                         Bad{"scatter,,Z", "an empty name"}, Bad{"Z,", "an empty name"},
                         Bad{"light01", "unknown layer 'light01'"}}) {
        std::string err;
        EXPECT_EQ(test::runCli(s.base + " --layers " + q(b.layers) + " -o " + q(s.dir.file("x.exr")), nullptr, &err), 2)
            << b.layers;
        EXPECT_TRUE(test::isOneErrorLine(err)) << err;
        EXPECT_TRUE(contains(err, b.says)) << err;
    }
    EXPECT_TRUE(test::filesContaining(s.dir.path(), "x.exr").empty());
}

}  // namespace
}  // namespace vdbmarch
