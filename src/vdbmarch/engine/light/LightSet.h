#pragma once
/// @file LightSet.h
/// A frame's lights, one list per type, so that the integrator loops over each type with
/// no branch on a light's kind at a sample. Each light keeps its index among the scene's
/// lights: per-light results land at that index and are summed in the scene's order, the
/// same sum (to the bit) as one mixed list gave.
#include <cstddef>
#include <variant>
#include <vector>

#include "vdbmarch/engine/field/MediumGeometry.h"
#include "vdbmarch/engine/light/LightSpec.h"

namespace vdbmarch {

struct LightSet {
    std::vector<DirectionalLight> directional;
    std::vector<PointLight> point;

    std::size_t size() const { return directional.size() + point.size(); }
    bool empty() const { return size() == 0; }

    /// @brief The scene's lights placed in the medium's index space, each in its type's list.
    static LightSet of(const std::vector<LightSpec>& specs, const MediumGeometry& geometry) {
        LightSet set;
        for (std::size_t i = 0; i < specs.size(); ++i)
            std::visit([&](const auto& spec) { set.add(spec.light(i, geometry)); }, specs[i]);
        return set;
    }

private:
    void add(const DirectionalLight& l) { directional.push_back(l); }
    void add(const PointLight& l) { point.push_back(l); }
};

}  // namespace vdbmarch
