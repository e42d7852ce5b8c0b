#pragma once
/// @file LightSpec.h
/// What a scene says of one light: one of the light types of this folder. A new type is
/// one more alternative here, beside its own file (its spec, parameters and engine light).
#include <cstddef>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "vdbmarch/engine/light/DirectionalLight.h"
#include "vdbmarch/engine/light/PointLight.h"

namespace vdbmarch {

using LightSpec = std::variant<DirectionalLightSpec, PointLightSpec>;
inline constexpr std::size_t kLightTypeCount = std::variant_size_v<LightSpec>;

namespace detail {
template <std::size_t... I>
LightSpec defaultLight(std::size_t type, std::index_sequence<I...>) {
    LightSpec out;
    ((type == I ? (out = std::variant_alternative_t<I, LightSpec>{}, 0) : 0), ...);
    return out;
}
}  // namespace detail

/// @brief The light of the type-th type (the variant's order) with its defaults.
inline LightSpec defaultLight(std::size_t type) {
    return detail::defaultLight(type, std::make_index_sequence<kLightTypeCount>{});
}

/// @brief "directional", "point": the type a scene names it by.
inline const char* lightType(const LightSpec& light) {
    return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kType; }, light);
}

/// @brief Every light type's name, in the variant's order.
inline const std::vector<std::string>& lightTypes() {
    static const std::vector<std::string> types = [] {
        std::vector<std::string> t;
        for (std::size_t i = 0; i < kLightTypeCount; ++i) t.emplace_back(lightType(defaultLight(i)));
        return t;
    }();
    return types;
}

/// @brief Whether a light's irradiance is the same everywhere (kUniform: a directional
/// light's), so that a pixel's bound needs no distance to it.
inline bool isUniform(const LightSpec& light) {
    return std::visit([](const auto& l) { return std::decay_t<decltype(l)>::kUniform; }, light);
}

/// @brief The light of type `type` with its defaults, or none for an unknown type.
inline std::optional<LightSpec> defaultLightOfType(const std::string& type) {
    for (std::size_t i = 0; i < kLightTypeCount; ++i)
        if (type == lightTypes()[i]) return defaultLight(i);
    return std::nullopt;
}

/// @brief Each direction parameter of the light normalised (normalizeLightDir), once it
/// has been checked to be non-zero and finite.
inline void normalizeLightDirs(LightSpec& light) {
    std::visit(
        [](auto& l) {
            for (const auto& param : l.params())
                if (param.kind == LightParamKind::Direction) l.*param.member = normalizeLightDir(l.*param.member);
        },
        light);
}

}  // namespace vdbmarch
