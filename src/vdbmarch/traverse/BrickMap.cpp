#include "vdbmarch/traverse/BrickMap.h"

#include <algorithm>
#include <limits>

#include "vdbmarch/traverse/CellWalk.h"

namespace vdbmarch {

BrickMap::BrickMap(const std::vector<Brick>& bricks) {
    if (bricks.empty()) return;
    Brick lo = bricks.front(), hi = bricks.front();
    for (const Brick& b : bricks)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], b[a]);
            hi[a] = std::max(hi[a], b[a]);
        }
    std::uint64_t count = 1;
    for (int a = 0; a < 3; ++a) {
        mDims[a] = int((std::int64_t(hi[a]) - lo[a]) / kBrick + 1);
        mBlockDims[a] = (mDims[a] + kBlock - 1) / kBlock;
        count *= std::uint64_t(mDims[a]);
        mOrigin[a] = lo[a];
    }
    if (count > kMaxBoxBricks) return;
    mBits.assign((count + 63) / 64, 0);
    mBlocks.assign(std::size_t(mBlockDims[0]) * mBlockDims[1] * mBlockDims[2], 0);
    for (const Brick& b : bricks) {
        const int i = (b[0] - lo[0]) / kBrick, j = (b[1] - lo[1]) / kBrick, k = (b[2] - lo[2]) / kBrick;
        const std::uint64_t n = (std::uint64_t(i) * mDims[1] + j) * mDims[2] + k;
        mBits[n >> 6] |= std::uint64_t(1) << (n & 63);
        mBlocks[(std::size_t(i / kBlock) * mBlockDims[1] + j / kBlock) * mBlockDims[2] + k / kBlock] = 1;
    }
}

void BrickMap::spans(const Ray& ray, double t0, double t1, SpanList& out) const {
    out.clear();
    if (empty()) return;
    constexpr double kBlockEdge = double(kBrick) * kBlock;
    const Vec3 hi = mOrigin + Vec3(mBlockDims[0], mBlockDims[1], mBlockDims[2]) * kBlockEdge;
    if (!clipToBox(ray, mOrigin, hi, t0, t1)) return;
    auto add = [&](double ta, double tb) {
        if (!(tb > ta)) return;
        if (!out.empty() && out.back().t1 >= ta) {
            out.back().t1 = std::max(out.back().t1, tb);
        } else {
            out.push_back({ta, tb});
        }
    };
    walkCells(ray, t0, t1, mOrigin, kBlockEdge, mBlockDims, [&](const std::array<int, 3>& block, double ta, double tb) {
        if (!mBlocks[(std::size_t(block[0]) * mBlockDims[1] + block[1]) * mBlockDims[2] + block[2]]) return true;
        const Vec3 origin = mOrigin + Vec3(block[0], block[1], block[2]) * kBlockEdge;
        const std::array<int, 3> first{block[0] * kBlock, block[1] * kBlock, block[2] * kBlock};
        const std::array<int, 3> dims{std::min(kBlock, mDims[0] - first[0]), std::min(kBlock, mDims[1] - first[1]),
                                      std::min(kBlock, mDims[2] - first[2])};
        double ca = ta, cb = tb;
        if (!clipToBox(ray, origin, origin + Vec3(dims[0], dims[1], dims[2]) * double(kBrick), ca, cb)) return true;
        walkCells(ray, ca, cb, origin, kBrick, dims, [&](const std::array<int, 3>& c, double sa, double sb) {
            if (brick(first[0] + c[0], first[1] + c[1], first[2] + c[2])) add(sa, sb);
            return true;
        });
        return true;
    });
}

}  // namespace vdbmarch
