#include "vdbmarch/traverse/Hdda.h"

#include <array>
#include <limits>

#include "vdbmarch/traverse/CellWalk.h"

namespace vdbmarch {

namespace {

using Node2Table = std::unordered_map<const Hdda::Node2*, Hdda::Node2Info>;

struct Context {
    const Ray& ray;
    double t0, t1;  // the ray's overlap with M; every reported span is clipped to it
    SpanList& out;
    const Node2Table& node2;
    Vec3 inv;  // 1 / ray.d per axis (0 where ray.d is 0, handled apart)
};

/// Occupied slots of a leaf-level node below which testing their boxes beats a walk.
constexpr std::size_t kDirectTestLimit = 24;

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

void visitChild(Context& c, const openvdb::FloatTree::LeafNodeType& leaf) {
    if (!leaf.isEmpty()) emitBox(c, leaf.origin(), int(leaf.DIM));
}

template <class NodeT>
void walkNode(Context& c, const NodeT& node, double ta, double tb);

void visitChild(Context& c, const Hdda::Node2& node) {
    const Hdda::Node2Info& info = c.node2.at(&node);
    if (info.content.lo.x > info.content.hi.x) return;  // only leaves without active voxels
    double a, b;
    if (!hit(c, info.content.lo, info.content.hi, a, b)) return;
    if (!info.direct) return walkNode(c, node, a, b);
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
                        visitChild(c, *table[n].getChild());
                    } else {
                        emitBox(c, org + openvdb::Coord(x * kChildDim, y * kChildDim, z * kChildDim), kChildDim);
                    }
                }
        return true;
    });
}

}  // namespace

Hdda::Hdda(const openvdb::FloatTree& tree) {
    auto grow = [](Box& into, const Box& b) {
        into.lo = vmin(into.lo, b.lo);
        into.hi = vmax(into.hi, b.hi);
    };
    const Box none{Vec3(std::numeric_limits<double>::max()), Vec3(std::numeric_limits<double>::lowest())};
    const auto& root = tree.root();
    for (auto it = root.cbeginChildOn(); it; ++it) {
        RootEntry e;
        e.box = none;
        e.node = &*it;
        for (auto n2 = it->cbeginChildOn(); n2; ++n2) {
            Node2Info info;
            info.content = none;
            for (auto leaf = n2->cbeginChildOn(); leaf; ++leaf) {
                if (leaf->isEmpty()) continue;
                Box b;
                dilatedBox(leaf->origin(), int(leaf->DIM), b.lo, b.hi);
                info.boxes.push_back(b);
                grow(info.content, b);
            }
            for (auto tile = n2->cbeginValueOn(); tile; ++tile) {
                Box b;
                dilatedBox(tile.getCoord(), int(Node2::ChildNodeType::DIM), b.lo, b.hi);
                info.boxes.push_back(b);
                grow(info.content, b);
            }
            info.direct = info.boxes.size() <= kDirectTestLimit;
            if (!info.direct) info.boxes.clear();
            grow(e.box, info.content);
            mNode2.emplace(&*n2, std::move(info));
        }
        for (auto tile = it->cbeginValueOn(); tile; ++tile) {
            Box b;
            dilatedBox(tile.getCoord(), int(Node2::DIM), b.lo, b.hi);
            grow(e.box, b);
        }
        if (e.box.lo.x <= e.box.hi.x) mRoot.push_back(e);  // a node with no content has no box
    }
    for (auto it = root.cbeginValueOn(); it; ++it) {
        RootEntry e;
        dilatedBox(it.getCoord(), int(Node1::DIM), e.box.lo, e.box.hi);
        mRoot.push_back(e);
    }
}

void Hdda::spans(const Ray& ray, double t0, double t1, SpanList& out) const {
    out.clear();
    const Vec3 inv(ray.d.x != 0 ? 1 / ray.d.x : 0, ray.d.y != 0 ? 1 / ray.d.y : 0, ray.d.z != 0 ? 1 / ray.d.z : 0);
    Context c{ray, t0, t1, out, mNode2, inv};
    for (const auto& e : mRoot) {
        double a, b;
        if (!hit(c, e.box.lo, e.box.hi, a, b)) continue;
        if (e.node) {
            walkNode(c, *e.node, a, b);
        } else if (b > a) {
            out.push_back({a, b});
        }
    }
    sortAndMerge(out);
}

}  // namespace vdbmarch
