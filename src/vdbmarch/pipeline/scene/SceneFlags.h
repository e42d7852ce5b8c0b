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

/// @brief "X,Y,Z,R,G,B" or "X,Y,Z,E": direction toward the light (normalised, non-zero),
/// then irradiance (>= 0).
LightSpec parseLightFlag(const std::string& flag, const std::string& text);

/// @brief "WxH", e.g. `--res 640x360`; both integers in [1, kMaxResolution].
/// @brief "X,Y,Z,R,G,B" or "X,Y,Z,I": a point light at world X,Y,Z of intensity I (W/sr).
LightSpec parsePointLightFlag(const std::string& flag, const std::string& text);

std::pair<int, int> parseResFlag(const std::string& flag, const std::string& text);

}  // namespace vdbmarch
