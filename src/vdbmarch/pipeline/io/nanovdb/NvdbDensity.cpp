#include "vdbmarch/pipeline/io/nanovdb/NvdbDensity.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <nanovdb/NanoVDB.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "vdbmarch/engine/field/nanovdb/NanoField.h"
#include "vdbmarch/pipeline/io/openvdb/GridCopy.h"
#include "vdbmarch/pipeline/io/openvdb/GridFields.h"

namespace vdbmarch {

namespace {

/// One leaf's or tile's share of the counts, summed in the tree's order afterwards so the
/// report is the same for any thread count.
struct Part {
    std::uint64_t nonFinite = 0, negative = 0, voxels = 0;
    double sum = 0, max = 0;
    bool positive = false;
    VoxelBox box;
    void add(float v, std::uint64_t n) {
        positive |= v > 0;
        sum += double(v) * double(n);
        max = std::max(max, double(v));
        voxels += n;
    }
    void expand(const VoxelBox& b) {
        for (int a = 0; a < 3; ++a) {
            box.lo[a] = box.empty() ? b.lo[a] : std::min(box.lo[a], b.lo[a]);
            box.hi[a] = box.empty() ? b.hi[a] : std::max(box.hi[a], b.hi[a]);
        }
    }
};

void combine(DensityCounts& c, VoxelBox& box, const Part& p) {
    c.nonFinite += p.nonFinite;
    c.negative += p.negative;
    c.positive |= p.positive;
    c.sum += p.sum;
    c.max = std::max(c.max, p.max);
    c.activeVoxels += p.voxels;
    if (p.box.empty()) return;
    for (int a = 0; a < 3; ++a) {
        box.lo[a] = box.empty() ? p.box.lo[a] : std::min(box.lo[a], p.box.lo[a]);
        box.hi[a] = box.empty() ? p.box.hi[a] : std::max(box.hi[a], p.box.hi[a]);
    }
}

/// Sanitises leaf values in place: inactive 0, active values as sanitise() maps them.
Part sanitiseLeaf(NanoLeaf& leaf) {
    Part p;
    float* values = leaf.data()->mValues;
    const nanovdb::Coord o = leaf.origin();
    for (std::uint32_t n = 0; n < NanoLeaf::SIZE; ++n) {
        if (!leaf.valueMask().isOn(n)) {
            values[n] = 0.0f;
            continue;
        }
        values[n] = sanitise(double(values[n]), p.nonFinite, p.negative);
        p.add(values[n], 1);
        const std::int32_t c[3] = {o[0] + std::int32_t(n >> 6), o[1] + std::int32_t((n >> 3) & 7), o[2] + std::int32_t(n & 7)};
        VoxelBox v;
        for (int a = 0; a < 3; ++a) v.lo[a] = v.hi[a] = c[a];
        p.expand(v);
    }
    return p;
}

/// Sanitises the tiles of the internal nodes of one level in place.
template <class NodeT>
void sanitiseNodes(NodeT* first, std::uint32_t count, Part& p) {
    for (std::uint32_t n = 0; n < count; ++n) {
        NodeT& node = first[n];
        for (std::uint32_t t = 0; t < NodeT::SIZE; ++t) {
            if (node.childMask().isOn(t)) continue;
            if (!node.valueMask().isOn(t)) {
                node.data()->setValue(t, 0.0f);
                continue;
            }
            const float v = sanitise(double(node.data()->getValue(t)), p.nonFinite, p.negative);
            node.data()->setValue(t, v);
            const std::uint64_t dim = NodeT::ChildNodeType::DIM;
            p.add(v, dim * dim * dim);
            p.expand(tileBox(node.offsetToGlobalCoord(t), std::int64_t(dim)));
        }
    }
}

/// model.md §1 over the whole tree, in place: the counts of the .vdb's sanitisedCopy.
DensityCounts sanitiseInPlace(NanoFloatGrid& grid) {
    DensityCounts c;
    NanoFloatTree& tree = grid.tree();
    auto& root = tree.root();
    c.background = root.background();
    root.data()->mBackground = 0.0f;
    const std::uint32_t leafCount = tree.nodeCount(0);
    std::vector<Part> parts(leafCount);
    NanoLeaf* leaves = tree.getFirstLeaf();
    tbb::parallel_for(tbb::blocked_range<std::uint32_t>(0, leafCount), [&](const tbb::blocked_range<std::uint32_t>& r) {
        for (std::uint32_t i = r.begin(); i != r.end(); ++i) parts[i] = sanitiseLeaf(leaves[i]);
    });
    VoxelBox box;
    for (const Part& p : parts) combine(c, box, p);
    Part tiles;
    sanitiseNodes(tree.template getFirstNode<1>(), tree.nodeCount(1), tiles);
    sanitiseNodes(tree.template getFirstNode<2>(), tree.nodeCount(2), tiles);
    for (std::uint32_t i = 0; i < root.tileCount(); ++i) {
        auto* tile = root.data()->tile(i);
        if (tile->isChild()) continue;
        if (!tile->state) {
            tile->value = 0.0f;
            continue;
        }
        tile->value = sanitise(double(tile->value), tiles.nonFinite, tiles.negative);
        const std::uint64_t dim = NanoFloatTree::RootType::ChildNodeType::DIM;
        tiles.add(tile->value, dim * dim * dim);
        tiles.expand(tileBox(tile->origin(), std::int64_t(dim)));
    }
    combine(c, box, tiles);
    c.activeLo = box.lo;
    c.activeHi = box.hi;
    return c;
}

/// The grid's map as the .vdb loader sees it: the OpenVDB transform NanoVDB's own
/// nanoToOpenVDB builds from it. OpenVDB simplifies a linear map (to a scale and a
/// translation where it is one) and rebuilds its matrix from that, which moves the last
/// bits (0.05 read back as 0.05 − 2 ulp): going the same way keeps a .nvdb's pixels those
/// of the .vdb it was converted from.
Affine affineOfMap(const nanovdb::Map& map) {
    auto mat = openvdb::math::Mat4d::identity();
    mat.setMat3(openvdb::math::Mat3d(map.mMatD));
    mat.transpose();  // NanoVDB's 3×3 is the transpose of OpenVDB's
    mat.setTranslation(openvdb::math::Vec3d(map.mVecD));
    return affineOf(*openvdb::math::Transform::createLinearTransform(mat));
}

}  // namespace

bool readsNatively(const NvdbGridInfo& g) { return g.type == "float" && g.gridClass != "level set"; }

std::shared_ptr<const DensityField> readNanoDensity(const std::string& path, const NvdbLayout& layout, std::size_t index,
                                                 const std::string& label, Interpolation interp, DensityCounts& counts,
                                                 bool& fits) {
    fits = true;
    NvdbGrid g = readNvdbGrid(path, layout, index);
    auto& grid = *reinterpret_cast<NanoFloatGrid*>(g.bytes.get());
    counts = sanitiseInPlace(grid);
    counts.memoryBytes = g.info.gridBytes;
    if (counts.activeVoxels == 0) return nullptr;
    const MediumGeometry geometry = placedGeometry(path, label, affineOfMap(grid.map()), counts.activeLo,
                                                   counts.activeHi, counts.activeVoxels, interp);
    std::shared_ptr<const DensityField> field = NanoField::over(std::move(g.bytes), geometry);
    fits = field != nullptr;
    return field;
}

}  // namespace vdbmarch
