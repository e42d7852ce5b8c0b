// The deep writer against OpenEXR's own deep reader: every band's counts and samples read
// back as written (empty pixels and an all-empty first band included), the windows and
// header kept; bands out of order and a file closed early are errors, not files.
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "pipeline/io/OutputTestSupport.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/exr/DeepExrWriter.h"

namespace vdbmarch {
namespace {

using test::ScratchDir;

/// Rows [y, y + rows) of a width-wide window at x: pixel p holds (p + row) % 4 samples.
DeepBand bandOf(int x, int y, int width, int rows, bool empty = false) {
    DeepBand b;
    b.x = x;
    b.y = y;
    b.width = width;
    b.rows = rows;
    for (int r = 0; r < rows; ++r)
        for (int i = 0; i < width; ++i) {
            const std::uint32_t n = empty ? 0 : std::uint32_t((i + y + r) % 4);
            b.counts.push_back(n);
            for (std::uint32_t s = 0; s < n; ++s) {
                const float z = float(y + r) + 0.25f * float(s) + 0.01f * float(i);
                b.samples.push_back({z, z + 0.2f, 0.1f * float(s + 1), float(i), float(y + r), float(s)});
            }
        }
    return b;
}

TEST(DeepExrWriter, BandsReadBackThroughOpenExr) {
    ScratchDir dir;
    const std::string path = dir.path() + "/d.exr";
    const int x = 3, y = 2, w = 7, h = 9, fullW = 12, fullH = 14;
    ExrMetadata meta;
    meta.sceneJson = "{\"vdb\": \"x.vdb\"}";
    std::vector<DeepBand> bands = {bandOf(x, y, w, 4, true), bandOf(x, y + 4, w, 4), bandOf(x, y + 8, w, 1)};
    {
        DeepExrWriter writer(path, "d.exr", x, y, w, h, fullW, fullH, "zip", meta, 0.05);
        for (const DeepBand& b : bands) writer.write(b);
        writer.finish();
        EXPECT_EQ(writer.samples(), bands[1].samples.size() + bands[2].samples.size());
    }
    Imf::DeepScanLineInputFile in(path.c_str());
    const Imf::Header& header = in.header();
    EXPECT_EQ(header.dataWindow().min.x, x);
    EXPECT_EQ(header.dataWindow().max.y, y + h - 1);
    EXPECT_EQ(header.displayWindow().max.x, fullW - 1);
    EXPECT_EQ(header.compression(), Imf::ZIPS_COMPRESSION);  // deep files take no zip
    EXPECT_EQ(header.findTypedAttribute<Imf::StringAttribute>("vdbmarch:scene")->value(), meta.sceneJson);
    EXPECT_FLOAT_EQ(header.findTypedAttribute<Imf::FloatAttribute>("vdbmarch:deepOpacity")->value(), 0.05f);
    // Counts, then every sample of every channel, addressed by absolute pixel.
    std::vector<unsigned> counts(std::size_t(w) * h);
    const std::ptrdiff_t origin = std::ptrdiff_t(y) * w + x;
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, (char*)(counts.data() - origin), sizeof(unsigned), sizeof(unsigned) * w));
    in.setFrameBuffer(fb);
    in.readPixelSampleCounts(y, y + h - 1);
    std::vector<DeepSample> expected;
    std::vector<unsigned> expectedCounts;
    for (const DeepBand& b : bands) {
        expected.insert(expected.end(), b.samples.begin(), b.samples.end());
        expectedCounts.insert(expectedCounts.end(), b.counts.begin(), b.counts.end());
    }
    ASSERT_EQ(counts, expectedCounts);
    std::vector<DeepSample> read(expected.size());
    const char* names[6] = {"Z", "ZBack", "A", "R", "G", "B"};  // DeepSample's field order
    std::vector<std::vector<char*>> pointers(6, std::vector<char*>(counts.size(), nullptr));
    std::size_t next = 0;
    for (std::size_t p = 0; p < counts.size(); ++p) {
        for (int c = 0; c < 6; ++c) pointers[std::size_t(c)][p] = reinterpret_cast<char*>(&read[next]) + c * sizeof(float);
        next += counts[p];
    }
    for (int c = 0; c < 6; ++c)
        fb.insert(names[c], Imf::DeepSlice(Imf::FLOAT, (char*)(pointers[std::size_t(c)].data() - origin), sizeof(char*),
                                           sizeof(char*) * w, sizeof(DeepSample)));
    in.setFrameBuffer(fb);
    in.readPixelSampleCounts(y, y + h - 1);  // again, for this frame buffer
    in.readPixels(y, y + h - 1);
    for (std::size_t i = 0; i < expected.size(); ++i) {
        EXPECT_EQ(read[i].z, expected[i].z) << i;
        EXPECT_EQ(read[i].zBack, expected[i].zBack) << i;
        EXPECT_EQ(read[i].a, expected[i].a) << i;
        EXPECT_EQ(read[i].r, expected[i].r) << i;
        EXPECT_EQ(read[i].g, expected[i].g) << i;
        EXPECT_EQ(read[i].b, expected[i].b) << i;
    }
}

TEST(DeepExrWriter, OutOfOrderOrUnfinishedIsAnError) {
    ScratchDir dir;
    ExrMetadata meta;
    {
        DeepExrWriter writer(dir.path() + "/a.exr", "a.exr", 0, 0, 5, 8, 5, 8, "none", meta, 0.02);
        EXPECT_THROW(writer.write(bandOf(0, 4, 5, 4)), Error);  // rows 0-3 first
        writer.write(bandOf(0, 0, 5, 4));
        EXPECT_THROW(writer.finish(), Error);  // rows 4-7 missing
    }
    EXPECT_THROW(DeepExrWriter(dir.path() + "/no/such/b.exr", "b.exr", 0, 0, 5, 8, 5, 8, "none", meta, 0.02), Error);
}

}  // namespace
}  // namespace vdbmarch
