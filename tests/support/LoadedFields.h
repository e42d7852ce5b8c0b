#pragma once
/// @file LoadedFields.h
/// A loaded density as its concrete field: a .vdb's SparseField, or whichever of
/// SparseField and NanoField a .nvdb's density is (VolumeLoader.h).
#include <gtest/gtest.h>

#include <stdexcept>

#include "vdbmarch/engine/field/nanovdb/NanoField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch::test {

/// @brief The density of `v` as the SparseField a .vdb loads into (throws if it is not one).
inline const SparseField& sparseOf(const LoadedVolume& v) {
    const auto* s = dynamic_cast<const SparseField*>(v.medium.get());
    if (!s) throw std::logic_error("the loaded density is not a SparseField");
    return *s;
}

/// @brief The density of `v` as a NanoField, or null when it is not one.
inline const NanoField* nanoOf(const LoadedVolume& v) { return dynamic_cast<const NanoField*>(v.medium.get()); }

/// @brief f(sampler) with a per-thread sampler of `v`'s density, whichever field it is.
template <class F>
void withSampler(const LoadedVolume& v, F&& f) {
    if (const NanoField* n = nanoOf(v)) {
        auto s = n->sampler();
        f(s);
    } else {
        auto s = sparseOf(v).sampler();
        f(s);
    }
}

}  // namespace vdbmarch::test
