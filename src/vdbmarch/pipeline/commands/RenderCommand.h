#pragma once
/// @file RenderCommand.h
/// `vdbmarch render` as a library call: the scene in, the outputs written atomically, the
/// figures for -v out. The CLI only parses flags into a RenderRequest.
#include <functional>
#include <optional>
#include <string>

#include "vdbmarch/pipeline/io/exr/ExrWriter.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/scene/Scene.h"

namespace vdbmarch {

struct RenderRequest {
    Scene scene;
    std::string output;   ///< the EXR
    std::string preview;  ///< optional display-referred image
    std::string deep;     ///< optional deep EXR (model.md §9)
    std::string logFile;    ///< --log-file, opened by the caller: only checked to be none of the outputs
    std::string sceneFile;  ///< --scene, already read: only checked to be none of the outputs
    double deepOpacity = kDefaultDeepOpacity;  ///< its deep_opacity, in (0, 1]
    DisplayChoice display;  ///< its OCIO config, display and view (defaults when empty)
    ExrOptions exr;
    RenderOptions options;
};

/// @brief Messages for the user: warnings always, details only when verbose.
struct RenderLog {
    std::function<void(const std::string&)> warning;
    std::function<void(const std::string&)> verbose;  ///< null when not verbose
};

/// @brief What a finished render did: the scene as resolved (camera defaults filled, the
/// grid's label, the absolute vdb path), its figures, and its wall time.
struct RenderSummary {
    Scene scene;
    RenderStats stats;
    double seconds = 0;
    bool emptyMedium = false;  ///< the grid was empty: the image is the background
};

/// @brief The checks runRender makes before it reads the volume (paths, formats, scene
/// ranges, frame limits, writable folders, the colour config); throws as runRender would.
/// Returns the preview's colour config, if a preview is asked for.
std::optional<DisplayConfig> checkRenderRequest(const RenderRequest& request);

/// @brief The camera runRender would use: the request's, its defaults filled from the
/// medium of request.scene.vdb (which is loaded for it; `empty`, if given, says whether
/// its grid was empty). Throws as runRender would.
CameraSpec defaultCameraOf(const RenderRequest& request, bool* empty = nullptr);

/// @brief Validates, loads, renders and writes. Throws Error with the right kind; on any
/// failure no output (and no temporary) is left behind.
RenderSummary runRender(RenderRequest request, const RenderLog& log);

}  // namespace vdbmarch
