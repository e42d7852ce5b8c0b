#include <gtest/gtest.h>

#include <vector>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/commands/WindowFlags.h"

namespace vdbmarch {
namespace {

TEST(PixelWindow, CropIsInclusiveExclusive) {
    const PixelWindow w = parseCrop("10,20,110,70", "--crop").resolve(640, 360);
    EXPECT_EQ(w, (PixelWindow{10, 20, 110, 70}));
    EXPECT_EQ(w.width(), 100);
    EXPECT_EQ(w.height(), 50);
    EXPECT_EQ(parseCrop("0,0,640,360", "--crop").resolve(640, 360), (PixelWindow{0, 0, 640, 360}));
}

TEST(PixelWindow, BadCropsAreUsageErrors) {
    for (const char* bad : {"", "1,2,3", "1,2,3,4,5", "3,0,3,4", "0,5,4,2", "-1,0,4,4", "a,b,c,d", "0,0,4,4 ", "0;0;4;4"})
        EXPECT_THROW(parseCrop(bad, "--crop"), Error) << bad;
    EXPECT_THROW(parseCrop("0,0,641,360", "--crop").resolve(640, 360), Error);
    EXPECT_THROW(parseCrop("0,0,640,361", "--crop").resolve(640, 360), Error);
}

TEST(PixelWindow, TilesAreRowBandsCoveringEveryRowOnce) {
    for (int h : {1, 7, 90, 361})
        for (int n = 1; n <= std::min(h, 9); ++n) {
            int next = 0;
            for (int i = 0; i < n; ++i) {
                const PixelWindow w = parseTile(std::to_string(i) + "/" + std::to_string(n), "--tile").resolve(33, h);
                EXPECT_EQ(w.x0, 0);
                EXPECT_EQ(w.x1, 33);
                EXPECT_EQ(w.y0, next) << i << "/" << n << " of " << h;
                EXPECT_GT(w.height(), 0);
                next = w.y1;
            }
            EXPECT_EQ(next, h);
        }
}

TEST(PixelWindow, BadTilesAreUsageErrors) {
    for (const char* bad : {"", "1", "4/4", "5/4", "0/0", "-1/4", "1/4/2", "a/b", "0/65537", "1 /4"})
        EXPECT_THROW(parseTile(bad, "--tile"), Error) << bad;
    EXPECT_THROW(parseTile("0/10", "--tile").resolve(640, 9), Error);  // more tiles than rows
}

}  // namespace
}  // namespace vdbmarch
