#pragma once
/// @file LightSet.h
/// A frame's lights, one list per type, so that the integrator loops over each type with
/// no branch on a light's kind at a sample. Each light keeps its index among the scene's
/// lights: per-light results land at that index and are summed in the scene's order, the
/// same sum (to the bit) as one mixed list gave.
#include <cstddef>
#include <vector>

#include "vdbmarch/engine/light/DirectionalLight.h"
#include "vdbmarch/engine/light/PointLight.h"

namespace vdbmarch {

struct LightSet {
    std::vector<DirectionalLight> directional;
    std::vector<PointLight> point;

    std::size_t size() const { return directional.size() + point.size(); }
    bool empty() const { return size() == 0; }
};

}  // namespace vdbmarch
