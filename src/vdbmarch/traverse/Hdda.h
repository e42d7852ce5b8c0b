#pragma once
/// @file Hdda.h
/// Hierarchical DDA over an OpenVDB float tree: reports the parameter intervals of a ray
/// that meet an active leaf (one with at least one active voxel) or an active tile, each
/// dilated by one voxel ([o − 1, o + dim]), skipping empty space at the coarsest level.
/// Includes OpenVDB: include it only from the few files that build or use the sparse medium.
#include <unordered_map>
#include <vector>

#include <openvdb/openvdb.h>

#include "vdbmarch/traverse/Ray.h"
#include "vdbmarch/traverse/Span.h"

namespace vdbmarch {

class Hdda {
public:
    /// @brief Prepares the root-level table of `tree`, which must outlive this object.
    explicit Hdda(const openvdb::FloatTree& tree);

    /// @brief Replaces `out` with the sorted, merged spans within [t0, t1].
    void spans(const Ray& ray, double t0, double t1, SpanList& out) const;

    using Node1 = openvdb::FloatTree::RootNodeType::ChildNodeType;  // 4096³, 32³ slots
    using Node2 = Node1::ChildNodeType;                              // 128³, 16³ slots of leaves
    struct Box {
        Vec3 lo, hi;
    };

    /// A leaf-level node's content box (the union of its children's dilated boxes: the
    /// walk is clipped to it) and, when it has few occupied slots, those boxes, which are
    /// cheaper to test directly than walking 16³ mostly empty slots.
    struct Node2Info {
        Box content;
        bool direct = false;
        std::vector<Box> boxes;
    };

private:
    struct RootEntry {
        Box box;                       // a tile's dilated box, or a node's content box
        const Node1* node = nullptr;   // null: an active root tile
    };
    std::vector<RootEntry> mRoot;
    std::unordered_map<const Node2*, Node2Info> mNode2;
};

}  // namespace vdbmarch
