#pragma once
/// @file BrickMap.h
/// A two-level occupancy bitmap over the medium's 8³-cell bricks (BrickCover.h), walked
/// with Amanatides–Woo: blocks of 8³ bricks first, then the bricks of the occupied blocks
/// (a block whose bricks are all occupied is one span for the whole-brick walk).
/// It answers spans without touching the VDB tree (no child-mask or table lookups): whole
/// bricks for walks that read every cell of a span anyway (the shadow rays), or each
/// brick's own box of cells that can hold density (the camera rays), found by the rank
/// of the brick's bit.
#include <array>
#include <cstdint>
#include <vector>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/core/Popcount.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"

namespace vdbmarch {

class BrickMap {
public:
    using Brick = BrickOrigin;

    /// A brick and the box of its cells that can hold density: cells origin + [lo, hi]
    /// per axis (offsets 0–7, inclusive), the cell c being [c, c + 1].
    struct Occupied {
        Brick origin;
        std::array<std::int8_t, 3> lo{{0, 0, 0}}, hi{{7, 7, 7}};
    };

    /// @brief Bricks past which a map is not worth its memory (a bit each over the bricks'
    /// bounding box): the caller keeps its own spans instead.
    static constexpr std::uint64_t kMaxBoxBricks = std::uint64_t(1) << 29;  // 64 MiB of bits

    BrickMap() = default;
    /// @brief Over `bricks` (any order); empty() when they are none, their box exceeds
    /// kMaxBoxBricks or the map would take more than `maxBytes` (bytesFor()).
    explicit BrickMap(const std::vector<Occupied>& bricks, std::uint64_t maxBytes = UINT64_MAX);
    /// @brief Whole bricks: the same as Occupied entries with their default (whole) boxes.
    explicit BrickMap(const std::vector<Brick>& bricks);

    bool empty() const { return mBits.empty(); }
    std::uint64_t bytes() const { return bytesFor(mBits.size() * 64, mBlocks.size(), mBoxes.size()); }
    /// @brief What a map over a box of `boxBricks` bricks in `blocks` blocks, `occupied`
    /// of them, takes: a bit and a share of the prefix counts per brick of the box, a byte
    /// per block, a box per occupied brick.
    static std::uint64_t bytesFor(std::uint64_t boxBricks, std::uint64_t blocks, std::uint64_t occupied) {
        const std::uint64_t words = (boxBricks + 63) / 64;
        return words * (sizeof(std::uint64_t) + sizeof(std::uint32_t)) + blocks + occupied * sizeof(Box);
    }

    /// @brief Replaces `out` with the merged spans of the occupied bricks within [t0, t1],
    /// in ray order.
    void spans(const Ray& ray, double t0, double t1, SpanList& out) const { walk<false>(ray, t0, t1, out); }

    /// @brief The same with each brick narrowed to its box of cells (widened by
    /// kBoxMargin against rounding): the tighter superset for walks that sample a span.
    void fineSpans(const Ray& ray, double t0, double t1, SpanList& out) const { walk<true>(ray, t0, t1, out); }

    std::size_t count() const { return mBoxes.size(); }
    /// @brief The occupied brick with this origin (a multiple of kBrickSize per axis): its
    /// index in origins(), or −1 where the brick is not occupied.
    std::int64_t slot(const Brick& origin) const {
        std::uint64_t c[3];
        for (int a = 0; a < 3; ++a) {
            c[a] = std::uint64_t(std::int64_t(origin[a]) - mLo[a]) >> kBrickShift;  // wraps below the box
            if (c[a] >= std::uint64_t(mDims[a])) return -1;
        }
        const std::uint64_t n = bitIndex(int(c[0]), int(c[1]), int(c[2]));
        return bit(n) ? std::int64_t(rank(n)) : -1;
    }
    /// @brief The occupied bricks' origins, sorted (x, then y, then z), each once.
    std::vector<Brick> origins() const;

    /// Voxels by which a box's slab test is widened: spans must contain every point of
    /// non-zero density, and the box's edges are where density reaches 0.
    static constexpr double kBoxMargin = 1.0 / 1024;

private:
    static constexpr int kBrick = kBrickSize, kBlock = 8;  // cells per brick, bricks per block (per axis)
    struct Box {
        std::int8_t lo[3], hi[3];
    };

    std::uint64_t bitIndex(int i, int j, int k) const { return (std::uint64_t(i) * mDims[1] + j) * mDims[2] + k; }
    bool bit(std::uint64_t n) const { return (mBits[n >> 6] >> (n & 63)) & 1; }
    /// The entry of set bit n in mBoxes: the set bits before it.
    std::uint32_t rank(std::uint64_t n) const {
        return mBefore[n >> 6] + popcount64(mBits[n >> 6] & ((std::uint64_t(1) << (n & 63)) - 1));
    }

    template <bool kFine>
    void walk(const Ray& ray, double t0, double t1, SpanList& out) const;

    Vec3 mOrigin;                // index-space corner of brick (0, 0, 0)
    std::array<std::int64_t, 3> mLo{};  // the same, as integers
    std::array<int, 3> mDims{};  // in bricks
    std::array<int, 3> mBlockDims{};
    std::vector<std::uint64_t> mBits;  // a bit per brick, x slowest
    enum BlockState : std::uint8_t { kNoBrick = 0, kSomeBricks = 1, kEveryBrick = 2 };
    std::vector<std::uint8_t> mBlocks;  // per block: none, some or every one of its bricks occupied
    std::vector<std::uint32_t> mBefore;  // set bits in the words of mBits before each
    std::vector<Box> mBoxes;             // each occupied brick's box, in bit order
};

}  // namespace vdbmarch
