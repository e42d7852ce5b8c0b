// Shadow-ray jitter streams: one per (camera step, light) for any number of lights, and
// the historical bits for the first 255 lights (the `lattice` estimator's images).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <vector>

#include "vdbmarch/engine/integrator/SampleHash.h"

namespace vdbmarch {
namespace {

/// The one-word encoding every image before issue #5 was made with.
std::uint64_t historicalStream(std::int64_t k, int light) { return (std::uint64_t(k + 1) << 8) ^ std::uint64_t(light + 1); }

TEST(SampleHash, FirstLightsKeepTheirStreamsAndOffsetsBitForBit) {
    for (std::int64_t k = -1; k < 3000; ++k)
        for (int l = 0; l < kOneWordStreamLights; ++l) {
            const ShadowStream s = shadowStream(k, l);
            ASSERT_EQ(s.extra, 0u) << k << " " << l;
            ASSERT_EQ(s.id, historicalStream(k, l)) << k << " " << l;
        }
    for (std::int64_t k : {std::int64_t(0), std::int64_t(77), (std::int64_t(1) << 40) + 3})
        for (int l : {0, 1, 100, 254}) {
            const double a = hashUniform(7u, 12345u, 3u, shadowStream(k, l));
            const double b = hashUniform(7u, 12345u, 3u, historicalStream(k, l));
            ASSERT_EQ(0, std::memcmp(&a, &b, sizeof a)) << k << " " << l;
        }
}

TEST(SampleHash, StreamsAreUniqueForUpTo4096Lights) {
    // Exhaustive over steps −1 … 999 (−1 is the light cache) and lights 0 … 4095, plus
    // the camera ray's stream 0: no two equal (before issue #5, light 255 of step 0
    // collided with the camera ray and light 256 + j with light j of the next step).
    std::vector<ShadowStream> all;
    all.reserve(1001 * 4096 + 1);
    all.push_back({0, 0});
    for (std::int64_t k = -1; k < 1000; ++k)
        for (int l = 0; l < 4096; ++l) all.push_back(shadowStream(k, l));
    std::sort(all.begin(), all.end());
    const auto dup = std::adjacent_find(all.begin(), all.end());
    EXPECT_TRUE(dup == all.end()) << "duplicate stream id " << dup->id << " extra " << dup->extra;
}

TEST(SampleHash, StreamsAreUniqueAtTheEncodingBorders) {
    // Around the step where the one-word encoding runs out (2⁵⁶) and around light 255.
    std::vector<ShadowStream> all{{0, 0}};
    const std::int64_t border = (std::int64_t(1) << 56) - 1;
    for (std::int64_t k : {std::int64_t(-1), std::int64_t(0), std::int64_t(1), border - 2, border - 1, border, border + 1,
                           (std::int64_t(1) << 62)})
        for (int l : {0, 1, 253, 254, 255, 256, 511, 512, 65535, 65536, 1 << 30, std::numeric_limits<int>::max()})
            all.push_back(shadowStream(k, l));
    std::sort(all.begin(), all.end());
    EXPECT_TRUE(std::adjacent_find(all.begin(), all.end()) == all.end());
}

TEST(SampleHash, OffsetsOfManyLightsDiffer) {
    // The offsets themselves (not only their streams) of one camera sample's 4096 shadow
    // rays at a few steps are all distinct, and lie in [0, 1).
    std::vector<double> u;
    for (std::int64_t k = 0; k < 4; ++k)
        for (int l = 0; l < 4096; ++l) u.push_back(hashUniform(1u, 99u, 0u, shadowStream(k, l)));
    for (double x : u) ASSERT_TRUE(x >= 0.0 && x < 1.0) << x;
    std::sort(u.begin(), u.end());
    EXPECT_TRUE(std::adjacent_find(u.begin(), u.end()) == u.end());
}

}  // namespace
}  // namespace vdbmarch
