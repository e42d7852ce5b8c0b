#pragma once
/// @file SceneCheck.h
/// Internal to scene/: the ranges of scene.md and the check of a whole Scene, shared by
/// the scene file (errors name "medium.g") and the flags (errors name "--g").
#include <limits>
#include <string>
#include <vector>

#include "vdbmarch/core/ClosestName.h"
#include "vdbmarch/pipeline/scene/Scene.h"

namespace vdbmarch::scenecheck {

/// @brief An interval with open or closed ends; it never contains NaN.
struct Range {
    double lo, hi;
    bool loOpen, hiOpen;
    bool contains(double v) const { return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi); }
    /// @brief E.g. "(-1, 1)" or "[0, inf)".
    std::string text() const;
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline const Range kNonNegative{0, kInf, false, true};  // half-open at inf: also "finite"
inline const Range kPositive{0, kInf, true, true};
inline const Range kFinite{-kInf, kInf, true, true};
inline const Range kG{-1, 1, true, true};
inline const Range kFov{0, 180, true, true};
inline const Range kResolution{1, kMaxResolution, false, false};
inline const Range kSpp{1, kMaxSpp, false, false};
inline const Range kSeed{0, 4294967296.0, false, true};
inline const Range kMinTransmittance{0, 1, false, true};  // 1 would stop every ray at once

/// Smallest field of view, degrees: below it the default framing distance r / sin(fov / 2)
/// leaves double precision for any medium.
inline constexpr double kMinFov = 1e-6;
/// Largest |coordinate| of eye and lookat, world units: squared distances stay finite.
inline constexpr double kMaxCoordinate = 1e150;
inline constexpr std::size_t kMaxLights = 1024;
inline constexpr std::size_t kMaxGridNameBytes = 1024;
inline constexpr std::size_t kMaxPathBytes = 4096;  // PATH_MAX

using vdbmarch::closestName;  // core/ClosestName.h

/// @brief `s` with control characters replaced, so that an error stays one line, and cut
/// to `maxChars` (with "...") so that a megabyte of text is not echoed back.
std::string printable(std::string s, std::size_t maxChars = 200);

/// @brief Every range of scene.md. A non-empty prefix ("scene.json: ") names file paths
/// ("scene.json: medium.g = 1.5 ..."); `flags` names flags instead ("--g 1.5 ...").
void checkScene(const Scene& s, const std::string& prefix, bool flags);

}  // namespace vdbmarch::scenecheck
