#pragma once
/// @file Densify.h
/// Building the dense medium from the sparse one (TraversalChoice.h says when).
#include <memory>

#include "vdbmarch/engine/field/TraversalChoice.h"

namespace vdbmarch {

class SparseField;
class DenseField;

/// @brief Copies the sanitised tree into a flat array over M's lattice points. The copy
/// must have been checked against the budget (chooseTraversal); an impossible size throws.
std::unique_ptr<DenseField> densify(const SparseField& sparse);

}  // namespace vdbmarch
