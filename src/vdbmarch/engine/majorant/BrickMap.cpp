#include "vdbmarch/engine/majorant/BrickMap.h"

#include <algorithm>
#include <limits>

#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/majorant/CellWalk.h"

namespace vdbmarch {

namespace {

std::vector<BrickMap::Occupied> whole(const std::vector<BrickMap::Brick>& bricks) {
    std::vector<BrickMap::Occupied> out(bricks.size());
    for (std::size_t i = 0; i < bricks.size(); ++i) out[i].origin = bricks[i];
    return out;
}

}  // namespace

BrickMap::BrickMap(const std::vector<Brick>& bricks) : BrickMap(whole(bricks)) {}

BrickMap::BrickMap(const std::vector<Occupied>& bricks, std::uint64_t maxBytes) {
    if (bricks.empty()) return;
    Brick lo = bricks.front().origin, hi = bricks.front().origin;
    for (const Occupied& b : bricks)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], b.origin[a]);
            hi[a] = std::max(hi[a], b.origin[a]);
        }
    // Offsets in 64 bits: origins span up to 2³² (int32 coordinates at both ends).
    std::uint64_t count = 1;
    for (int a = 0; a < 3; ++a) {
        mDims[a] = int((std::int64_t(hi[a]) - lo[a]) / kBrick + 1);
        mBlockDims[a] = (mDims[a] + kBlock - 1) / kBlock;
        count = saturatingMul(count, std::uint64_t(mDims[a]));
        mOrigin[a] = lo[a];
        mLo[a] = lo[a];
    }
    if (count > kMaxBoxBricks) return;
    const std::uint64_t blocks = std::uint64_t(mBlockDims[0]) * mBlockDims[1] * mBlockDims[2];
    if (bytesFor(count, blocks, bricks.size()) > maxBytes) return;
    mBits.assign((count + 63) / 64, 0);
    mBlocks.assign(blocks, 0);
    auto cell = [&](const Brick& o, int a) { return int((std::int64_t(o[a]) - lo[a]) / kBrick); };
    auto index = [&](const Brick& o) { return bitIndex(cell(o, 0), cell(o, 1), cell(o, 2)); };
    std::vector<std::uint16_t> inBlock(blocks, 0);  // occupied bricks per block, each once
    for (const Occupied& b : bricks) {
        const std::uint64_t n = index(b.origin);
        if (bit(n)) continue;
        mBits[n >> 6] |= std::uint64_t(1) << (n & 63);
        const int i = cell(b.origin, 0), j = cell(b.origin, 1), k = cell(b.origin, 2);
        ++inBlock[(std::size_t(i / kBlock) * mBlockDims[1] + j / kBlock) * mBlockDims[2] + k / kBlock];
    }
    for (int bi = 0; bi < mBlockDims[0]; ++bi)
        for (int bj = 0; bj < mBlockDims[1]; ++bj)
            for (int bk = 0; bk < mBlockDims[2]; ++bk) {
                const std::size_t b = (std::size_t(bi) * mBlockDims[1] + bj) * mBlockDims[2] + bk;
                const int capacity = std::min(kBlock, mDims[0] - bi * kBlock) * std::min(kBlock, mDims[1] - bj * kBlock) *
                                     std::min(kBlock, mDims[2] - bk * kBlock);
                mBlocks[b] = inBlock[b] == 0 ? kNoBrick : (inBlock[b] == capacity ? kEveryBrick : kSomeBricks);
            }
    mBefore.resize(mBits.size());
    std::uint32_t set = 0;
    for (std::size_t w = 0; w < mBits.size(); ++w) {
        mBefore[w] = set;
        set += popcount64(mBits[w]);
    }
    // A brick listed twice keeps the union of its boxes.
    const Box none{{7, 7, 7}, {0, 0, 0}};
    mBoxes.assign(set, none);
    for (const Occupied& b : bricks) {
        Box& box = mBoxes[rank(index(b.origin))];
        for (int a = 0; a < 3; ++a) {
            box.lo[a] = std::min(box.lo[a], b.lo[a]);
            box.hi[a] = std::max(box.hi[a], b.hi[a]);
        }
    }
}

std::vector<BrickMap::Brick> BrickMap::origins() const {
    std::vector<Brick> out;
    out.reserve(count());
    // Bit order is x slowest, z fastest: the lexicographic order of the origins.
    for (std::size_t w = 0; w < mBits.size(); ++w)
        for (std::uint64_t bits = mBits[w]; bits != 0; bits &= bits - 1) {
            const std::uint64_t n = w * 64 + popcount64((bits & (~bits + 1)) - 1);  // the lowest set bit
            const std::uint64_t k = n % std::uint64_t(mDims[2]), ij = n / std::uint64_t(mDims[2]);
            const std::uint64_t j = ij % std::uint64_t(mDims[1]), i = ij / std::uint64_t(mDims[1]);
            const std::int64_t c[3] = {std::int64_t(i), std::int64_t(j), std::int64_t(k)};
            Brick o;
            for (int a = 0; a < 3; ++a) o[a] = int(std::int64_t(mOrigin[a]) + c[a] * kBrick);
            out.push_back(o);
        }
    return out;
}

template <bool kFine>
void BrickMap::walk(const Ray& ray, double t0, double t1, SpanList& out) const {
    out.clear();
    if (empty()) return;
    // Bricks come in ray order; a widened box (a ray grazing the face it was widened
    // across) may start before the last span: then the list is sorted once at the end.
    bool sorted = true;
    auto add = [&](double ta, double tb) {
        if (!(tb > ta)) return;
        if (!out.empty() && ta < out.back().t0) sorted = false;
        if (sorted) {
            appendSpan(out, ta, tb);
        } else {
            out.push_back({ta, tb});
        }
    };
    walkNested(
        ray, t0, t1, mOrigin, double(kBrick), kBlock, mDims,
        [&](const std::array<int, 3>& block, double ta, double tb) {
            const std::uint8_t state = mBlocks[(std::size_t(block[0]) * mBlockDims[1] + block[1]) * mBlockDims[2] + block[2]];
            if (kFine || state != kEveryBrick) return state != kNoBrick;
            // Whole bricks, every one of the block's: one span over its box (clipped to the
            // map as walkNested clips it), the union its bricks' spans would merge into.
            Vec3 lo, hi;
            for (int a = 0; a < 3; ++a) {
                lo[a] = mOrigin[a] + double(block[a]) * (kBlock * kBrick);
                hi[a] = lo[a] + double(std::min(kBlock, mDims[a] - block[a] * kBlock)) * kBrick;
            }
            double ca = ta, cb = tb;
            if (clipToBox(ray, lo, hi, ca, cb)) add(ca, cb);
            return false;
        },
        [&](const std::array<int, 3>& c, double sa, double sb) {
            const std::uint64_t n = bitIndex(c[0], c[1], c[2]);
            if (!bit(n)) return;
            if constexpr (!kFine) {
                add(sa, sb);
            } else {
                const Box& b = mBoxes[rank(n)];
                const Vec3 brick = mOrigin + Vec3(c[0], c[1], c[2]) * double(kBrick);
                const Vec3 blo(b.lo[0] - kBoxMargin, b.lo[1] - kBoxMargin, b.lo[2] - kBoxMargin);
                const Vec3 bhi(b.hi[0] + 1 + kBoxMargin, b.hi[1] + 1 + kBoxMargin, b.hi[2] + 1 + kBoxMargin);
                double ba = t0, bb = t1;
                if (clipToBox(ray, brick + blo, brick + bhi, ba, bb)) add(ba, bb);
            }
        });
    if (!sorted) sortAndMerge(out);
}

template void BrickMap::walk<false>(const Ray&, double, double, SpanList&) const;
template void BrickMap::walk<true>(const Ray&, double, double, SpanList&) const;

}  // namespace vdbmarch
