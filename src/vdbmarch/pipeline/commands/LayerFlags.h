#pragma once
/// @file LayerFlags.h
/// `--layers LIST` read into the engine's LayerRequest (model.md §9), and what each layer
/// means, as the EXR header says it.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "vdbmarch/engine/film/Layers.h"
#include "vdbmarch/pipeline/scene/Scene.h"

namespace vdbmarch {

/// @brief A comma-separated list of scatter, light<N> (N < lightCount), emission,
/// background, transmittance, Z or all (every one of them, each light included); repeats
/// are one, an empty name ("a,,b", a trailing comma) is an error. Errors (usage) name
/// `what`, the word, and the closest known one.
LayerRequest parseLayers(const std::string& text, std::size_t lightCount, const std::string& what = "--layers");

/// @brief The layers of `request` in the film's order, each with one line saying what it
/// holds in `scene`'s terms (its light's kind, direction or position, and power).
std::vector<std::pair<std::string, std::string>> layerMeanings(const LayerRequest& request, const Scene& scene);

}  // namespace vdbmarch
