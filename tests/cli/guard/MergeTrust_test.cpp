/// @file MergeTrust_test.cpp
/// `merge` trusts nothing a tile says (issue #23 item 4): a tile holding a NaN, an Inf or
/// a negative value (vdbmarch writes none), a render time that is not a time, a
/// non-finite camera matrix or a scene that does not read is exit 3 naming the tile (and
/// the pixel and channel), with no output written.
#include <gtest/gtest.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

using test::CliRun;
namespace fs = std::filesystem;

/// A tile's channels as float, row-major over its data window, and its header.
struct TileImage {
    Imf::Header header;
    std::vector<std::string> names;
    std::vector<std::vector<float>> planes;
    int x0 = 0, y0 = 0, width = 0, height = 0;
};

Imf::FrameBuffer slices(TileImage& t) {
    Imf::FrameBuffer fb;
    for (std::size_t c = 0; c < t.names.size(); ++c) {
        char* base = reinterpret_cast<char*>(t.planes[c].data()) -
                     (std::ptrdiff_t(t.y0) * t.width + t.x0) * std::ptrdiff_t(sizeof(float));
        fb.insert(t.names[c], Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * std::size_t(t.width)));
    }
    return fb;
}

TileImage readTile(const std::string& path) {
    Imf::InputFile in(path.c_str());
    TileImage t;
    t.header = in.header();
    const Imath::Box2i dw = in.header().dataWindow();
    t.x0 = dw.min.x, t.y0 = dw.min.y, t.width = dw.max.x - dw.min.x + 1, t.height = dw.max.y - dw.min.y + 1;
    for (auto c = in.header().channels().begin(); c != in.header().channels().end(); ++c) {
        t.names.emplace_back(c.name());
        t.planes.emplace_back(std::size_t(t.width) * t.height);
    }
    in.setFrameBuffer(slices(t));
    in.readPixels(dw.min.y, dw.max.y);
    return t;
}

void writeTile(TileImage t, const std::string& path) {
    Imf::OutputFile out(path.c_str(), t.header);
    out.setFrameBuffer(slices(t));
    out.writePixels(t.height);
}

struct Tiles : test::GuardBox {
    Tiles() {
        for (int i = 0; i < 2; ++i) {
            const CliRun r = test::runIn(dir.path(), render("-o t" + std::to_string(i) + ".exr --tile " +
                                                            std::to_string(i) + "/2"));
            EXPECT_EQ(r.code, 0) << r.err;
        }
    }
    /// Tile 1 changed by `tamper`, then merged.
    CliRun mergeWith(const std::function<void(TileImage&)>& tamper) const {
        TileImage t = readTile(dir.file("t1.exr"));
        tamper(t);
        writeTile(t, dir.file("bad.exr"));
        return test::runIn(dir.path(), "merge t0.exr bad.exr -o m.exr");
    }
};

TEST(MergeTrust, ANonFiniteOrNegativePixelNamesTileAndPixelAndChannel) {
    Tiles tiles;
    const float values[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -0.25f};
    const char* shown[] = {"NaN", "Inf", "-0.25"};
    for (int k = 0; k < 3; ++k) {
        int px = 0, py = 0;
        const CliRun r = tiles.mergeWith([&](TileImage& t) {
            // Channel G of the tile's third pixel of its second row.
            const std::size_t g = std::size_t(std::find(t.names.begin(), t.names.end(), "G") - t.names.begin());
            t.planes[g][std::size_t(t.width) + 2] = values[k];
            px = t.x0 + 2, py = t.y0 + 1;
        });
        EXPECT_TRUE(test::refusedWith(r, 3, {"'bad.exr'", "pixel (" + std::to_string(px) + ", " + std::to_string(py) + ")",
                                             "channel G", shown[k]}))
            << shown[k];
        EXPECT_FALSE(fs::exists(tiles.dir.file("m.exr")));
    }
    const CliRun ok = test::runIn(tiles.dir.path(), "merge t0.exr t1.exr -o m.exr");
    EXPECT_EQ(ok.code, 0) << ok.err;
}

TEST(MergeTrust, AHeaderMergeWouldCopyIsChecked) {
    Tiles tiles;
    EXPECT_TRUE(test::refusedWith(tiles.mergeWith([](TileImage& t) {
        t.header.insert("vdbmarch:renderSeconds", Imf::FloatAttribute(std::numeric_limits<float>::quiet_NaN()));
    }), 3, {"'bad.exr'", "vdbmarch:renderSeconds"}));
    EXPECT_TRUE(test::refusedWith(tiles.mergeWith([](TileImage& t) {
        Imath::M44f m;
        m[3][0] = std::numeric_limits<float>::infinity();
        t.header.insert("worldToNDC", Imf::M44fAttribute(m));
    }), 3, {"'bad.exr'", "worldToNDC"}));
    EXPECT_TRUE(test::refusedWith(tiles.mergeWith([](TileImage& t) {
        t.header.insert("vdbmarch:scene", Imf::StringAttribute("{\"camera\": 7}"));
    }), 3, {"'bad.exr'", "vdbmarch:scene", "camera"}));
    EXPECT_FALSE(fs::exists(tiles.dir.file("m.exr")));
}

}  // namespace
}  // namespace vdbmarch
