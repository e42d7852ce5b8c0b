#pragma once
/// @file Layers.h
/// The output layers of model.md §9 a frame is asked for: extra film channels beside the
/// beauty, each one term of the image equation, named as OpenEXR layers ("scatter.R", …)
/// so that a compositor takes them apart. The beauty never changes with them.
#include <string>
#include <vector>

namespace vdbmarch {

struct LayerRequest;

/// A layer that is one term of the image rather than one light's share (light<N>): its
/// name, the LayerRequest flag that asks for it, and what it holds (the EXR header's
/// `vdbmarch:layer.<name>`). In the film's order; the light layers follow `scatter`.
struct TermLayer {
    const char* name;
    bool LayerRequest::*flag;
    const char* meaning;
};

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
    /// emission, background, transmittance, Z (kTermLayers, the lights after the first).
    std::vector<std::string> names() const;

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

/// Every term layer, in the film's order: the one list the parser, the film, the header and
/// the help take the names from.
inline constexpr TermLayer kTermLayers[] = {
    {"scatter", &LayerRequest::scatter, "single-scattered light of every light (the sum of the light layers)"},
    {"emission", &LayerRequest::emission, "light emitted by the medium, attenuated to the camera"},
    {"background", &LayerRequest::background, "the background seen through the medium, T(0,inf) x background"},
    {"transmittance", &LayerRequest::transmittance, "transmittance of the camera ray through the medium, T(0,inf)"},
    {"Z", &LayerRequest::z, "distance along the camera ray where mean_rgb T first falls to 0.5 (largest float: never)"},
};

inline std::vector<std::string> LayerRequest::names() const {
    std::vector<std::string> out;
    for (const TermLayer& t : kTermLayers) {
        if (this->*t.flag) out.push_back(t.name);
        if (t.flag == &LayerRequest::scatter)
            for (const int l : lights) out.push_back("light" + std::to_string(l));
    }
    return out;
}

/// "scatter, light<N>, emission, background, transmittance, Z": the names a list may hold
/// (with `lightName` for the light layers), for messages and help.
inline std::string layerNamesText(const std::string& lightName = "light<N>") {
    std::string out;
    for (const TermLayer& t : kTermLayers) {
        out += (out.empty() ? "" : ", ") + std::string(t.name);
        if (t.flag == &LayerRequest::scatter) out += ", " + lightName;
    }
    return out;
}

/// The value of the Z channel where mean_rgb T never falls to 0.5: the largest float, as
/// deep compositing expects of an empty pixel (model.md §9).
inline constexpr float kEmptyZ = 3.402823466e+38f;

}  // namespace vdbmarch
