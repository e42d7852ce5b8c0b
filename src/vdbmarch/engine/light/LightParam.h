#pragma once
/// @file LightParam.h
/// A light type as a scene sees it: a few named vector parameters. The scene file, the
/// flags, the range checks and the layer meanings (pipeline/scene/LightScene) are written
/// once over these, so a new light type is one more file in this folder.
#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

enum class LightParamKind {
    Direction,  ///< toward the light: non-zero and finite, normalised once checked
    Position,   ///< world: finite, within the scene's coordinate limit
    Power,      ///< per channel, finite and ≥ 0 (irradiance, intensity); one number is grey
};

template <class Spec>
struct LightParam {
    const char* key;  ///< lights[i].<key> in a scene file
    Vec3 Spec::*member;
    LightParamKind kind;
    const char* meaning;  ///< a layer's meaning says "<meaning> <value>"
    bool required;        ///< no default: a scene file must give it
};

}  // namespace vdbmarch
