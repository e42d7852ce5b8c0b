#include <gtest/gtest.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/sequence/FrameList.h"
#include "vdbmarch/pipeline/sequence/FramePattern.h"

namespace vdbmarch {
namespace {

using Frames = std::vector<int>;

TEST(FrameList, RangesStepsAndLists) {
    EXPECT_EQ(parseFrameList("1001-1004", "f"), (Frames{1001, 1002, 1003, 1004}));
    EXPECT_EQ(parseFrameList("1001-1010x4", "f"), (Frames{1001, 1005, 1009}));
    EXPECT_EQ(parseFrameList("1,5,9-12", "f"), (Frames{1, 5, 9, 10, 11, 12}));
    EXPECT_EQ(parseFrameList("7", "f"), (Frames{7}));
    EXPECT_EQ(parseFrameList("0-0", "f"), (Frames{0}));
    EXPECT_EQ(parseFrameList("3-3x5", "f"), (Frames{3}));
    EXPECT_EQ(parseFrameList("999999999", "f"), (Frames{kMaxFrame}));
}

TEST(FrameList, OrderIsKeptAndRepeatsRenderOnce) {
    EXPECT_EQ(parseFrameList("10,1-3,2,10", "f"), (Frames{10, 1, 2, 3}));
}

TEST(FrameList, MalformedItemsAreUsageErrorsNamingTheItem) {
    for (const char* bad : {"", ",", "1,", ",1", "a", "1-", "-5", "5-3", "1-10x0", "1-10x", "1x2", "1 - 3", " 1",
                            "1.5", "+1", "1-3y2", "1000000000", "1;2", "1--3", "0x10"}) {
        try {
            parseFrameList(bad, "--frames");
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Usage) << bad;
            EXPECT_EQ(std::string(e.what()).rfind("--frames", 0), 0u) << e.what();
        }
    }
}

TEST(FrameList, TooManyFramesAreRefusedNotQueued) {
    EXPECT_NO_THROW(parseFrameList("1-1000000", "f"));
    EXPECT_THROW(parseFrameList("0-1000000", "f"), Error);
    EXPECT_THROW(parseFrameList("0-999999999", "f"), Error);
}

TEST(FrameList, GapsAndRangesAreDescribedCompactly) {
    EXPECT_EQ(describeGaps({1001, 1002, 1005, 1007}), "1003-1004, 1006");
    EXPECT_EQ(describeGaps({1, 2, 3}), "");
    EXPECT_EQ(describeGaps({}), "");
    EXPECT_EQ(describeGaps({0, kMaxFrame}), "1-999999998");  // no enumeration
    EXPECT_EQ(describeFrames({5, 1, 2, 3, 9}), "1-3, 5, 9");
    EXPECT_EQ(describeFrames({}), "");
}

}  // namespace
}  // namespace vdbmarch
