#pragma once
/// @file RayLayers.h
/// One camera ray's terms of the image equation kept apart, for model.md §9's layers.
#include <cstddef>
#include <limits>
#include <vector>

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

/// The terms of one camera ray kept apart for model.md §9's layers (LayerSink, StepSinks.h):
/// they add up to Radiance::L, each accumulated with the same weights as L itself.
struct RayLayers {
    std::vector<Rgb> light;  ///< in-scattered light per scene light
    Rgb scatter{0.0};        ///< Σ over lights
    Rgb emission{0.0};       ///< the j term
    double z = std::numeric_limits<double>::infinity();  ///< first step with mean_rgb T ≤ 0.5

    void reset(std::size_t lights) {
        light.assign(lights, Rgb(0.0));
        scatter = emission = Rgb(0.0);
        z = std::numeric_limits<double>::infinity();
    }
};

}  // namespace vdbmarch
