#pragma once
/// @file EngineError.h
/// What the engine refuses, named by problem, never by a flag, a scene field or a file:
/// the pipeline (pipeline/commands/EngineMessages) words it for the user, in the terms
/// they gave it (`--light-cache on`, the grid of `cloud.vdb`, ...).
#include <string>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {

enum class EngineProblem {
    GridIndexRange,          ///< the index box is too close to the int32 limits
    LightCacheWithoutExact,  ///< the cache was required with the lattice estimator
    LightCacheOverBudget,    ///< the cache was required and cannot fit the memory budget
    DenseCopyOverBudget,     ///< the dense DDA was required and its copy cannot fit
    CropOutsideFrame,        ///< a crop window reaches past the frame
    TilesOverRows,           ///< more row bands than the frame has rows
    LayerOfMissingLight,     ///< a light<N> layer beyond the frame's lights
};

class EngineError : public Error {
public:
    /// @brief `detail` says what is wrong in the engine's terms (sizes, counts, windows).
    EngineError(ErrorKind kind, EngineProblem problem, const std::string& detail)
        : Error(kind, detail), mProblem(problem) {}
    EngineProblem problem() const { return mProblem; }

private:
    EngineProblem mProblem;
};

}  // namespace vdbmarch
