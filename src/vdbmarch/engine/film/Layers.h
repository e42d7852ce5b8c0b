#pragma once
/// @file Layers.h
/// The output layers of model.md §9 a frame is asked for: extra film channels beside the
/// beauty, each one term of the image equation, named as OpenEXR layers ("scatter.R", …)
/// so that a compositor takes them apart. The beauty never changes with them.
#include <string>
#include <vector>

namespace vdbmarch {

struct LayerRequest {
    bool scatter = false;        ///< Σ over lights of the in-scattered term
    std::vector<int> lights;     ///< light<N> alone, N in the scene's order, ascending, unique
    bool emission = false;       ///< the j term (model.md §8)
    bool background = false;     ///< T(0,∞) · background
    bool transmittance = false;  ///< T(0,∞) per channel
    bool z = false;              ///< where mean_rgb T first falls to 0.5 or less

    bool any() const { return scatter || !lights.empty() || emission || background || transmittance || z; }
    /// Whether the marcher must keep the terms apart along the ray (background and
    /// transmittance come from T, which it keeps anyway).
    bool splitsTerms() const { return scatter || !lights.empty() || emission || z; }

    /// @brief The layers' names in the film's (and header's) order: scatter, light0…,
    /// emission, background, transmittance, Z.
    std::vector<std::string> names() const {
        std::vector<std::string> out;
        if (scatter) out.push_back("scatter");
        for (const int l : lights) out.push_back("light" + std::to_string(l));
        if (emission) out.push_back("emission");
        if (background) out.push_back("background");
        if (transmittance) out.push_back("transmittance");
        if (z) out.push_back("Z");
        return out;
    }

    /// @brief Their channels, after the beauty's: "layer.R", "layer.G", "layer.B" per RGB
    /// layer and "Z", the one channel OpenEXR's deep and depth conventions name so.
    std::vector<std::string> channels() const {
        std::vector<std::string> out;
        for (const std::string& n : names()) {
            if (n == "Z") {
                out.push_back(n);
                continue;
            }
            for (const char* c : {".R", ".G", ".B"}) out.push_back(n + c);
        }
        return out;
    }
};

/// The value of the Z channel where mean_rgb T never falls to 0.5: the largest float, as
/// deep compositing expects of an empty pixel (model.md §9).
inline constexpr float kEmptyZ = 3.402823466e+38f;

}  // namespace vdbmarch
