#pragma once
/// @file BrickMap.h
/// A two-level occupancy bitmap over the medium's 8³-cell bricks (BrickCover.h), walked
/// with Amanatides–Woo: blocks of 8³ bricks first, then the bricks of the occupied blocks.
/// It answers coarse spans (whole bricks, a superset of the fine spans) for walks that
/// read every cell or sample of a span anyway — the shadow rays — without touching the
/// VDB tree: no child-mask or table lookups, a bit per brick.
#include <array>
#include <cstdint>
#include <vector>

#include "vdbmarch/traverse/Ray.h"
#include "vdbmarch/traverse/Span.h"

namespace vdbmarch {

class BrickMap {
public:
    using Brick = std::array<int, 3>;  ///< a brick's origin, each a multiple of 8

    /// @brief Bricks past which a map is not worth its memory (a bit each over the bricks'
    /// bounding box): the caller keeps its own spans instead.
    static constexpr std::uint64_t kMaxBoxBricks = std::uint64_t(1) << 29;  // 64 MiB of bits

    BrickMap() = default;
    /// @brief Over `bricks` (any order); empty() when they are none or their box exceeds
    /// kMaxBoxBricks.
    explicit BrickMap(const std::vector<Brick>& bricks);

    bool empty() const { return mBits.empty(); }
    std::uint64_t bytes() const { return mBits.size() * sizeof(std::uint64_t) + mBlocks.size(); }

    /// @brief Replaces `out` with the merged spans of the occupied bricks within [t0, t1],
    /// in ray order.
    void spans(const Ray& ray, double t0, double t1, SpanList& out) const;

private:
    static constexpr int kBrick = 8, kBlock = 8;  // cells per brick, bricks per block (per axis)

    bool brick(int i, int j, int k) const {
        const std::uint64_t n = (std::uint64_t(i) * mDims[1] + j) * mDims[2] + k;
        return (mBits[n >> 6] >> (n & 63)) & 1;
    }

    Vec3 mOrigin;                // index-space corner of brick (0, 0, 0)
    std::array<int, 3> mDims{};  // in bricks
    std::array<int, 3> mBlockDims{};
    std::vector<std::uint64_t> mBits;  // a bit per brick, x slowest
    std::vector<std::uint8_t> mBlocks;  // whether a block holds an occupied brick
};

}  // namespace vdbmarch
