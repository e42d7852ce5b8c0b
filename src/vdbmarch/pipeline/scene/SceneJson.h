#pragma once
/// @file SceneJson.h
/// The scene file of scene.md: parsing, validation and the resolved scene as JSON.
/// Every failure is a one-line usageError that names the field (or flag) and the value.
#include <cstddef>
#include <string>

#include "vdbmarch/pipeline/scene/Scene.h"

namespace vdbmarch {

/// @brief Parses scene.md's JSON; missing fields keep Scene's defaults, a relative `vdb`
/// resolves against sceneDir, and messages start with "sourceName: ".
Scene sceneFromJson(const std::string& text, const std::string& sceneDir,
                    const std::string& sourceName);

/// Largest scene file read, bytes (1 MiB: thousands of lights).
inline constexpr std::size_t kMaxSceneFileBytes = std::size_t(1) << 20;
/// Deepest nesting of arrays and objects in a scene file (scene.md needs 3).
inline constexpr int kMaxSceneDepth = 16;

/// @brief Reads and parses a scene file; relative paths resolve against its folder. Only a
/// regular file of at most kMaxSceneFileBytes is read (a FIFO or device is refused).
Scene loadSceneFile(const std::string& path);

/// @brief The scene as JSON that sceneFromJson parses back to an identical Scene.
/// @note `vdb`, `grid`, `camera.eye` and `camera.lookat` are written only when set.
std::string sceneToJson(const Scene& s);

/// @brief The range checks of scene.md for a scene built from flags; errors name the flag.
/// @note An `eye`-only camera's view depends on the medium, so `up ∥ view` is then left
/// to the camera.
void validateScene(const Scene& s);

/// @brief "auto" | "hdda" | "dda"; `what` names the source in the error, e.g. "--traversal".
Traversal parseTraversal(const std::string& text, const std::string& what);

/// @brief "trilinear" | "nearest"; `what` names the source in the error.
Interpolation parseInterpolation(const std::string& text, const std::string& what);

/// @brief "exact" | "lattice"; `what` names the source in the error.
ShadowEstimator parseShadowEstimator(const std::string& text, const std::string& what);
/// @brief "auto", "on" or "off", else a usage error naming `what`.
LightCacheMode parseLightCacheMode(const std::string& text, const std::string& what);
BlackbodyMode parseBlackbodyMode(const std::string& text, const std::string& what);

}  // namespace vdbmarch
