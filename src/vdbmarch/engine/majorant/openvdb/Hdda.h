#pragma once
/// @file Hdda.h
/// Hierarchical DDA over an OpenVDB float tree: reports the parameter intervals of a ray
/// that meet the support of the density, skipping empty space at the coarsest level. A
/// leaf contributes the box of its non-zero active voxels dilated by one voxel (the reach
/// of trilinear interpolation), an active tile its whole box dilated likewise.
/// Includes OpenVDB: include it only from the few files that build or use the sparse medium.
#include <cstdint>
#include <vector>

#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Popcount.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"

namespace vdbmarch {

class Hdda {
public:
    /// @brief Prepares the tables of `tree`, which must outlive this object.
    explicit Hdda(const openvdb::FloatTree& tree);

    /// @brief Replaces `out` with the sorted, merged spans within [t0, t1]. `coarse`: a
    /// leaf-level node whose leaves and tiles fill most of their union reports the union
    /// whole, for walks that read every cell of a span anyway (the exact shadow estimator).
    void spans(const Ray& ray, double t0, double t1, SpanList& out, bool coarse = false) const;

    using Node1 = openvdb::FloatTree::RootNodeType::ChildNodeType;  // 4096³, 32³ slots
    using Node2 = Node1::ChildNodeType;                              // 128³, 16³ slots of leaves
    struct Box {
        Vec3 lo, hi;
    };

    /// The rank of each set bit of a node's child mask: the position of a child's entry in
    /// a packed array, found with a popcount instead of a hash lookup.
    struct ChildRank {
        std::vector<std::uint64_t> words;
        std::vector<std::uint32_t> before;  // set bits in the words before each word
        std::uint32_t operator()(openvdb::Index n) const {
            const std::uint64_t below = words[n >> 6] & ((std::uint64_t(1) << (n & 63)) - 1);
            return before[n >> 6] + popcount64(below);
        }
    };

    /// A leaf's non-zero voxels' box dilated by one voxel, relative to its origin (lo in
    /// [−1, 6], hi in [1, 8]); lo > hi: the leaf holds no density.
    struct LeafBox {
        std::int8_t lo[3], hi[3];
    };

    /// A leaf-level node: its content box (the union of its children's boxes: the walk is
    /// clipped to it), its leaves' boxes in child order and, when it has few occupied
    /// slots, those boxes in world form, cheaper to test directly than walking 16³ slots.
    struct Node2Info {
        Box content;
        bool direct = false;
        bool full = false;  // its boxes fill most of `content` (kFullFraction)
        std::vector<Box> boxes;
        ChildRank rank;
        std::vector<LeafBox> leaves;
    };

    struct RootEntry {
        Box box;                        // a tile's dilated box, or a node's content box
        const Node1* node = nullptr;    // null: an active root tile
        ChildRank rank;                 // of the node's Node2 children
        std::uint32_t firstInfo = 0;    // their Node2Info entries start here
    };

private:
    std::vector<RootEntry> mRoot;
    std::vector<Node2Info> mNode2;
};

}  // namespace vdbmarch
