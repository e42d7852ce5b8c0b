#pragma once
/// @file EngineMessages.h
/// The engine's refusals (EngineError) worded for the person who asked: with the flag or
/// scene field they used and the file and grid they named.
#include <string>
#include <utility>

#include "vdbmarch/engine/EngineError.h"
#include "vdbmarch/pipeline/scene/Scene.h"

namespace vdbmarch {

/// @brief e.g. "--light-cache on: the light cache approximates the exact shadow
/// estimator; use --shadow-estimator exact or --light-cache off".
std::string engineMessage(const EngineError& e, const Scene& scene);

/// @brief `f()`, with an EngineError it throws rethrown as an Error of the same kind in
/// engineMessage's words.
template <typename F>
decltype(auto) inUserTerms(const Scene& scene, F&& f) {
    try {
        return std::forward<F>(f)();
    } catch (const EngineError& e) {
        throw Error(e.kind(), engineMessage(e, scene));
    }
}

}  // namespace vdbmarch
