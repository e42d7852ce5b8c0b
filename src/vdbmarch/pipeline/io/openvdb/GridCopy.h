#pragma once
/// @file GridCopy.h
/// Internal to the loader: a grid's active topology copied into a float tree with each
/// value mapped on the way (the density's sanitising of model.md §1, a colour
/// component's clamp of §8), leaf by leaf in parallel, counting what was changed.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>

#include <openvdb/tree/LeafManager.h>

#include "vdbmarch/core/openvdb/Grids.h"

namespace vdbmarch {

struct Counts {
    std::atomic<std::uint64_t> nonFinite{0}, negative{0};
    std::atomic<bool> inconsistent{false};
    std::atomic<bool> positive{false};  ///< some active value is > 0 once mapped
    // The mapped active values' sum and largest (tiles counted once per voxel they cover).
    std::mutex statsMutex;
    double sum = 0, max = 0;
    void addStats(double s, double m) {
        std::lock_guard<std::mutex> lock(statsMutex);
        sum += s;
        max = std::max(max, m);
    }
};

inline float sanitise(double v, std::uint64_t& nonFinite, std::uint64_t& negative) {
    if (!std::isfinite(v)) {
        ++nonFinite;
        return 0.0f;
    }
    if (v < 0) {
        ++negative;
        return 0.0f;
    }
    const float f = static_cast<float>(v);
    return std::isfinite(f) ? f : (++nonFinite, 0.0f);
}

/// Copies the active topology of `src` into a float tree whose inactive values are all 0
/// and whose active values are value(v, nonFinite, negative) of the source's, leaf by leaf
/// in parallel.
template <class SrcGridT, class Value>
openvdb::FloatGrid::Ptr mappedCopy(const SrcGridT& src, Counts& counts, Value value) {
    auto out = openvdb::FloatGrid::create(std::make_shared<openvdb::FloatTree>(src.tree(), 0.0f, openvdb::TopologyCopy()));
    out->setTransform(src.transform().copy());
    out->setName(src.getName());

    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(out->tree());
    leaves.foreach([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
        std::uint64_t nf = 0, neg = 0;
        const auto* srcLeaf = src.tree().probeConstLeaf(leaf.origin());
        if (!srcLeaf) {
            // The copy's topology came from src, so this means src's tree is inconsistent
            // (checkTopology refuses that before we get here).
            counts.inconsistent = true;
            return;
        }
        bool positive = false;
        double sum = 0, max = 0;
        for (auto it = leaf.beginValueOn(); it; ++it) {
            const float v = value(srcLeaf->getValue(it.pos()), nf, neg);
            positive |= v > 0;
            sum += v;
            max = std::max(max, double(v));
            it.setValue(v);
        }
        counts.nonFinite += nf;
        counts.negative += neg;
        if (positive) counts.positive = true;
        counts.addStats(sum, max);
    });
    // Active tiles above the leaf level read as their (mapped) value.
    auto tiles = out->tree().beginValueOn();
    tiles.setMaxDepth(openvdb::FloatTree::ValueOnIter::LEAF_DEPTH - 1);
    typename SrcGridT::ConstAccessor acc = src.getConstAccessor();
    std::uint64_t nf = 0, neg = 0;
    for (; tiles; ++tiles) {
        const float v = value(acc.getValue(tiles.getCoord()), nf, neg);
        if (v > 0) counts.positive = true;
        counts.addStats(double(v) * double(tiles.getVoxelCount()), v);
        tiles.setValue(v);
    }
    counts.nonFinite += nf;
    counts.negative += neg;
    return out;
}

/// The density's copy (model.md §1): NaN/Inf → 0, negative → 0.
template <class SrcGridT>
openvdb::FloatGrid::Ptr sanitisedCopy(const SrcGridT& src, Counts& counts) {
    return mappedCopy(src, counts, [](auto v, std::uint64_t& nf, std::uint64_t& neg) {
        return sanitise(double(v), nf, neg);
    });
}

/// A colour component (model.md §8): NaN/±Inf → 0, then clamped to [0, 1].
inline float clampedColor(double v, std::uint64_t& nonFinite) {
    if (!std::isfinite(v)) {
        ++nonFinite;
        return 0.0f;
    }
    return static_cast<float>(std::clamp(v, 0.0, 1.0));
}

}  // namespace vdbmarch
