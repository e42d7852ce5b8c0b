#pragma once
/// @file SceneFlags.h
/// Strict parsing of scene flag values (scene.md): each failure is a usageError that
/// names the flag and the text. Ranges beyond syntax are validateScene's job.
#include <string>
#include <utility>

#include "vdbmarch/pipeline/scene/Scene.h"

namespace vdbmarch {

/// @brief One finite number, e.g. `--g 0.3`; rejects "nan", "inf", hex and trailing text.
double parseNumberFlag(const std::string& flag, const std::string& text);

/// @brief An integer in [lo, hi], e.g. `--seed 7`; rejects "1.5" and out-of-range values.
long long parseIntegerFlag(const std::string& flag, const std::string& text, long long lo, long long hi);

/// @brief "x,y,z", three finite numbers, e.g. `--eye 0,0,4`.
Vec3 parseVec3Flag(const std::string& flag, const std::string& text);

/// @brief "r,g,b" or one number for all three channels, e.g. `--sigma-s 2`.
Rgb parseRgbFlag(const std::string& flag, const std::string& text);

/// @brief A light of the type-th type (LightSpec's order) from its flag (the type's
/// kFlag): its parameters in order, three numbers each, a power given last may be one;
/// directions normalised and non-zero, powers >= 0. E.g. `--light 0,1,0,3` (direction,
/// irradiance), `--point-light 0,0,2,5` (position, intensity).
LightSpec parseLightFlag(std::size_t type, const std::string& text);

/// @brief "WxH", e.g. `--res 640x360`; both integers in [1, kMaxResolution].
std::pair<int, int> parseResFlag(const std::string& flag, const std::string& text);

}  // namespace vdbmarch
