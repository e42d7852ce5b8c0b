// The EXR carries its own scene: re-rendering from the header gives the same pixels, and
// the thread count never changes them (through the real binary and real OIIO reads).
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <fstream>

#include "support/TestVolumes.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch {
namespace {

struct ExrImage {
    std::vector<float> pixels;
    std::vector<std::string> channels;
    OIIO::TypeDesc format;
    std::string scene;
};

ExrImage readExr(const std::string& path) {
    ExrImage out;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return out;
    const OIIO::ImageSpec& spec = in->spec();
    out.channels = spec.channelnames;
    out.format = spec.format;
    out.scene = spec.get_string_attribute("vdbmarch:scene");
    out.pixels.resize(std::size_t(spec.width) * spec.height * spec.nchannels);
    in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, out.pixels.data());
    return out;
}

std::string blobFile() {
    static const std::string path = [] {
        auto grid = test::sampleFunction(openvdb::math::Transform::createLinearTransform(0.06), openvdb::Vec3d(-1.1),
                                         openvdb::Vec3d(1.1), test::blobDensity);
        return test::writeVdb("replay-blob.vdb", {grid});
    }();
    return path;
}

TEST(SceneReplay, HeaderSceneReRendersTheSamePixels) {
    const std::string dir = test::tempDir(), a = dir + "/replay-a.exr", b = dir + "/replay-b.exr";
    ASSERT_EQ(0, test::runCli("render " + blobFile() + " -o " + a +
                              " --res 40x30 --spp 2 --g 0.3 --sigma-s 3,4,5 --sigma-a 0.2 --seed 5"
                              " --light 0.2,0.9,0.1,2,2,1.5 --light -1,0,0.3,0.5"));
    const ExrImage first = readExr(a);
    ASSERT_EQ(first.channels, (std::vector<std::string>{"R", "G", "B", "A"}));
    EXPECT_EQ(first.format, OIIO::TypeDesc::FLOAT);
    // The stored scene is complete: it re-parses, with the resolved camera and grid.
    const Scene s = sceneFromJson(first.scene, "", "header");
    ASSERT_TRUE(s.camera.eye.has_value());
    EXPECT_EQ(s.grid, "density");
    EXPECT_EQ(s.lights.size(), 2u);
    EXPECT_EQ(s.render.seed, 5u);

    const std::string scenePath = dir + "/replay.json";
    std::ofstream(scenePath) << first.scene;
    ASSERT_EQ(0, test::runCli("render --scene " + scenePath + " -o " + b + " --threads 1"));
    const ExrImage second = readExr(b);
    ASSERT_EQ(first.pixels.size(), second.pixels.size());
    EXPECT_EQ(first.pixels, second.pixels);  // bit-identical, across thread counts too
    double alpha = 0;
    for (std::size_t i = 3; i < first.pixels.size(); i += 4) alpha += first.pixels[i];
    EXPECT_GT(alpha, 1.0);  // not an empty image
}

TEST(SceneReplay, HalfOutputHoldsHalfChannels) {
    const std::string out = test::tempDir() + "/replay-half.exr";
    ASSERT_EQ(0, test::runCli("render " + blobFile() + " -o " + out + " --res 16x12 --half --compression piz"));
    EXPECT_EQ(readExr(out).format, OIIO::TypeDesc::HALF);
}

}  // namespace
}  // namespace vdbmarch
