#include "vdbmarch/engine/majorant/openvdb/Hdda.h"

#include <array>
#include <limits>

#include <tbb/parallel_for.h>

#include "vdbmarch/engine/majorant/CellWalk.h"
#include "vdbmarch/engine/majorant/openvdb/LeafBounds.h"

namespace vdbmarch {

namespace {

struct Context {
    const Ray& ray;
    double t0, t1;  // the ray's overlap with M; every reported span is clipped to it
    SpanList& out;
    const std::vector<Hdda::Node2Info>& infos;
    Vec3 inv;  // 1 / ray.d per axis (0 where ray.d is 0, handled apart)
    const Hdda::RootEntry* entry = nullptr;  // the node being walked
    const Hdda::Node2Info* info = nullptr;   // and the leaf-level node within it
    bool coarse = false;  // full leaf-level nodes report their content box whole
};

/// Occupied slots of a leaf-level node below which testing their boxes beats a walk.
constexpr std::size_t kDirectTestLimit = 24;

/// Share of its content box that a leaf-level node's boxes must fill for coarse spans to
/// report the box whole: a few empty cells cost the cell walk less than the slot walk.
constexpr double kFullFraction = 0.7;

/// Box [o − 1, o + dim] in index space: the support of trilinear interpolation of [o, o + dim − 1].
inline void dilatedBox(const openvdb::Coord& o, int dim, Vec3& lo, Vec3& hi) {
    lo = Vec3(o.x() - 1.0, o.y() - 1.0, o.z() - 1.0);
    hi = Vec3(o.x() + double(dim), o.y() + double(dim), o.z() + double(dim));
}

/// The slab test of clipToBox with precomputed reciprocals: box tests dominate the walk.
inline bool hit(const Context& c, const Vec3& lo, const Vec3& hi, double& a, double& b) {
    a = c.t0;
    b = c.t1;
    for (int i = 0; i < 3; ++i) {
        const double o = c.ray.o[i];
        if (c.ray.d[i] == 0) {
            if (o < lo[i] || o > hi[i]) return false;
            continue;
        }
        double ta = (lo[i] - o) * c.inv[i], tb = (hi[i] - o) * c.inv[i];
        if (ta > tb) std::swap(ta, tb);
        if (ta > a) a = ta;
        if (tb < b) b = tb;
        if (!(a <= b)) return false;
    }
    return true;
}

inline void emitBox(Context& c, const openvdb::Coord& o, int dim) {
    Vec3 lo, hi;
    dilatedBox(o, dim, lo, hi);
    double a, b;
    if (hit(c, lo, hi, a, b) && b > a) c.out.push_back({a, b});
}

inline void emitLeaf(Context& c, const openvdb::Coord& o, const Hdda::LeafBox& b) {
    if (b.lo[0] > b.hi[0]) return;
    const Vec3 lo(o.x() + double(b.lo[0]), o.y() + double(b.lo[1]), o.z() + double(b.lo[2]));
    const Vec3 hi(o.x() + double(b.hi[0]), o.y() + double(b.hi[1]), o.z() + double(b.hi[2]));
    double a, e;
    if (hit(c, lo, hi, a, e) && e > a) c.out.push_back({a, e});
}

void visitChild(Context& c, const openvdb::FloatTree::LeafNodeType& leaf, openvdb::Index n) {
    emitLeaf(c, leaf.origin(), c.info->leaves[c.info->rank(n)]);
}

template <class NodeT>
void walkNode(Context& c, const NodeT& node, double ta, double tb);

void visitChild(Context& c, const Hdda::Node2& node, openvdb::Index n) {
    const Hdda::Node2Info& info = c.infos[c.entry->firstInfo + c.entry->rank(n)];
    if (info.content.lo.x > info.content.hi.x) return;  // only leaves without density
    double a, b;
    if (!hit(c, info.content.lo, info.content.hi, a, b)) return;
    if (c.coarse && info.full) {
        if (b > a) c.out.push_back({a, b});
        return;
    }
    if (!info.direct) {
        c.info = &info;
        return walkNode(c, node, a, b);
    }
    for (const Hdda::Box& box : info.boxes) {
        double ba, bb;
        if (hit(c, box.lo, box.hi, ba, bb) && bb > ba) c.out.push_back({ba, bb});
    }
}

/// Visits every slot of `node` whose dilated box the ray meets in [ta, tb]. The walk runs
/// over the slot grid padded by a ring of virtual cells, and from each visited cell also
/// looks at the slot above it in each axis when the segment comes within one voxel of
/// it: a child the ray only passes beside still has density within its dilated box.
template <class NodeT>
void walkNode(Context& c, const NodeT& node, double ta, double tb) {
    using Child = typename NodeT::ChildNodeType;
    constexpr int kSlots = 1 << NodeT::LOG2DIM;
    constexpr int kChildDim = Child::DIM;
    const openvdb::Coord org = node.origin();
    const Vec3 gridOrigin(org.x() - double(kChildDim), org.y() - double(kChildDim), org.z() - double(kChildDim));
    const std::array<int, 3> dims{kSlots + 2, kSlots + 2, kSlots + 2};
    const auto* table = node.getTable();

    // Internal children already walked from a neighbouring cell; repeated leaves are
    // cheaper to emit twice (the merge absorbs them) than to look up.
    std::array<openvdb::Index, 32> recent;
    std::size_t recentCount = 0;
    auto seen = [&](openvdb::Index n) {
        for (std::size_t i = 0; i < std::min(recentCount, recent.size()); ++i)
            if (recent[i] == n) return true;
        recent[recentCount++ % recent.size()] = n;
        return false;
    };
    constexpr bool kLeafChildren = Child::LEVEL == 0;

    walkCells(c.ray, ta, tb, gridOrigin, kChildDim, dims, [&](const std::array<int, 3>& cell, double ca, double cb) {
        const Vec3 pa = c.ray.at(ca), pb = c.ray.at(cb);
        int from[3], to[3];
        for (int i = 0; i < 3; ++i) {
            const int s = cell[i] - 1;  // real slot index
            const double cellHi = org[i] + double(s + 1) * kChildDim;
            const double hi = std::max(pa[i], pb[i]);
            // A slot's dilated box [o − 1, o + dim] reaches one voxel below the slot and
            // not above it, so only the next slot up can be near; 1.001 is a margin, the
            // exact box test decides.
            from[i] = std::max(0, s);
            to[i] = std::min(kSlots - 1, hi > cellHi - 1.001 ? s + 1 : s);
        }
        for (int x = from[0]; x <= to[0]; ++x)
            for (int y = from[1]; y <= to[1]; ++y)
                for (int z = from[2]; z <= to[2]; ++z) {
                    const openvdb::Index n = (x << (2 * NodeT::LOG2DIM)) + (y << NodeT::LOG2DIM) + z;
                    const bool child = node.isChildMaskOn(n);
                    if (!child && !node.isValueMaskOn(n)) continue;
                    if (child) {
                        if (!kLeafChildren && seen(n)) continue;
                        visitChild(c, *table[n].getChild(), n);
                    } else {
                        emitBox(c, org + openvdb::Coord(x * kChildDim, y * kChildDim, z * kChildDim), kChildDim);
                    }
                }
        return true;
    });
}


template <class MaskT>
Hdda::ChildRank rankOf(const MaskT& mask) {
    Hdda::ChildRank r;
    r.words.assign((MaskT::SIZE + 63) / 64, 0);
    for (auto it = mask.beginOn(); it; ++it) r.words[it.pos() >> 6] |= std::uint64_t(1) << (it.pos() & 63);
    r.before.resize(r.words.size());
    std::uint32_t count = 0;
    for (std::size_t w = 0; w < r.words.size(); ++w) {
        r.before[w] = count;
        count += popcount64(r.words[w]);
    }
    return r;
}

/// The box of a leaf's non-zero active voxels, dilated by one voxel, relative to its origin.
Hdda::LeafBox leafBox(const openvdb::FloatTree::LeafNodeType& leaf) {
    const openvdb::CoordBBox bounds = nonZeroBounds(leaf);
    Hdda::LeafBox b;
    for (int a = 0; a < 3; ++a) {
        b.lo[a] = std::int8_t(bounds.empty() ? 1 : bounds.min()[a] - leaf.origin()[a] - 1);  // empty: lo > hi
        b.hi[a] = std::int8_t(bounds.empty() ? 0 : bounds.max()[a] - leaf.origin()[a] + 1);
    }
    return b;
}

Hdda::Box worldBox(const openvdb::Coord& o, const Hdda::LeafBox& b) {
    return {Vec3(o.x() + double(b.lo[0]), o.y() + double(b.lo[1]), o.z() + double(b.lo[2])),
            Vec3(o.x() + double(b.hi[0]), o.y() + double(b.hi[1]), o.z() + double(b.hi[2]))};
}

}  // namespace

Hdda::Hdda(const openvdb::FloatTree& tree) {
    auto grow = [](Box& into, const Box& b) {
        into.lo = vmin(into.lo, b.lo);
        into.hi = vmax(into.hi, b.hi);
    };
    const Box none{Vec3(std::numeric_limits<double>::max()), Vec3(std::numeric_limits<double>::lowest())};
    const auto& root = tree.root();
    std::vector<const Node2*> nodes;
    for (auto it = root.cbeginChildOn(); it; ++it) {
        RootEntry e;
        e.node = &*it;
        e.rank = rankOf(it->getChildMask());
        e.firstInfo = std::uint32_t(nodes.size());
        for (auto n2 = it->cbeginChildOn(); n2; ++n2) nodes.push_back(&*n2);
        mRoot.push_back(std::move(e));
    }
    // Leaf boxes read every voxel once: in parallel, each node's entry on its own.
    mNode2.resize(nodes.size());
    tbb::parallel_for(std::size_t(0), nodes.size(), [&](std::size_t i) {
        const Node2& node = *nodes[i];
        Node2Info& info = mNode2[i];
        info.content = none;
        info.rank = rankOf(node.getChildMask());
        // Voxels the boxes hold (a box of n voxels a side spans n + 1 dilated: they overlap
        // only by that dilation), against those of the content box, below.
        auto voxels = [](const Box& b) { return (b.hi.x - b.lo.x - 1) * (b.hi.y - b.lo.y - 1) * (b.hi.z - b.lo.z - 1); };
        double filled = 0;
        auto add = [&](const Box& b) {
            info.boxes.push_back(b);
            grow(info.content, b);
            filled += voxels(b);
        };
        for (auto leaf = node.cbeginChildOn(); leaf; ++leaf) {
            const LeafBox lb = leafBox(*leaf);
            info.leaves.push_back(lb);
            if (lb.lo[0] > lb.hi[0]) continue;
            add(worldBox(leaf->origin(), lb));
        }
        for (auto tile = node.cbeginValueOn(); tile; ++tile) {
            Box b;
            dilatedBox(tile.getCoord(), int(Node2::ChildNodeType::DIM), b.lo, b.hi);
            add(b);
        }
        info.direct = info.boxes.size() <= kDirectTestLimit;
        info.full = !info.boxes.empty() && filled >= kFullFraction * voxels(info.content);
        if (!info.direct) std::vector<Box>().swap(info.boxes);
    });
    std::vector<RootEntry> kept;
    for (RootEntry& e : mRoot) {
        e.box = none;
        const std::uint32_t end = e.firstInfo + std::uint32_t(e.node->getChildMask().countOn());
        for (std::uint32_t i = e.firstInfo; i < end; ++i) grow(e.box, mNode2[i].content);
        for (auto tile = e.node->cbeginValueOn(); tile; ++tile) {
            Box b;
            dilatedBox(tile.getCoord(), int(Node2::DIM), b.lo, b.hi);
            grow(e.box, b);
        }
        if (e.box.lo.x <= e.box.hi.x) kept.push_back(std::move(e));  // a node with no content has no box
    }
    mRoot = std::move(kept);
    for (auto it = root.cbeginValueOn(); it; ++it) {
        RootEntry e;
        dilatedBox(it.getCoord(), int(Node1::DIM), e.box.lo, e.box.hi);
        mRoot.push_back(std::move(e));
    }
}

void Hdda::spans(const Ray& ray, double t0, double t1, SpanList& out, bool coarse) const {
    out.clear();
    const Vec3 inv(ray.d.x != 0 ? 1 / ray.d.x : 0, ray.d.y != 0 ? 1 / ray.d.y : 0, ray.d.z != 0 ? 1 / ray.d.z : 0);
    Context c{ray, t0, t1, out, mNode2, inv};
    c.coarse = coarse;
    for (const auto& e : mRoot) {
        double a, b;
        if (!hit(c, e.box.lo, e.box.hi, a, b)) continue;
        if (e.node) {
            c.entry = &e;
            walkNode(c, *e.node, a, b);
        } else if (b > a) {
            out.push_back({a, b});
        }
    }
    sortAndMerge(out);
}

}  // namespace vdbmarch
