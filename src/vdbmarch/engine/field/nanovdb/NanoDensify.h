#pragma once
/// @file NanoDensify.h
/// Building the dense medium from a NanoVDB one (TraversalChoice.h says when).
#include <memory>

namespace vdbmarch {

class NanoField;
class DenseField;

/// @brief Copies the sanitised tree into a flat array over M's lattice points, as
/// densify(SparseField) does (field/openvdb/Densify.h).
std::unique_ptr<DenseField> densify(const NanoField& nano);

}  // namespace vdbmarch
