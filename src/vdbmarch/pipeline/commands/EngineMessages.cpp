#include "vdbmarch/pipeline/commands/EngineMessages.h"

#include <fmt/format.h>

namespace vdbmarch {

std::string engineMessage(const EngineError& e, const Scene& scene) {
    const std::string detail = e.what();
    switch (e.problem()) {
        case EngineProblem::GridIndexRange:
            return fmt::format("{}: grid '{}': {}; such a grid cannot be rendered", scene.vdb, scene.grid, detail);
        case EngineProblem::LightCacheWithoutExact:
            return "--light-cache on: " + detail + "; use --shadow-estimator exact or --light-cache off";
        case EngineProblem::LightCacheOverBudget:
            return "--light-cache: " + detail;
        case EngineProblem::DenseCopyOverBudget:
            return "--traversal dda: " + detail;
        case EngineProblem::CropOutsideFrame:
            return "--crop " + detail;
        case EngineProblem::TilesOverRows:
            return "--tile " + detail;
        case EngineProblem::LayerOfMissingLight:
            return "--layers: " + detail;
    }
    return detail;
}

}  // namespace vdbmarch
