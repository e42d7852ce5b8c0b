#pragma once
/// @file RenderCommand.h
/// `vdbmarch render` as a library call: the scene in, the outputs written atomically, the
/// figures for -v out. The CLI only parses flags into a RenderRequest.
#include <functional>
#include <string>

#include "vdbmarch/output/ExrWriter.h"
#include "vdbmarch/render/Renderer.h"
#include "vdbmarch/scene/Scene.h"

namespace vdbmarch {

struct RenderRequest {
    Scene scene;
    std::string output;   ///< the EXR
    std::string preview;  ///< optional display-referred image
    ExrOptions exr;
    RenderOptions options;
};

/// @brief Messages for the user: warnings always, details only when verbose.
struct RenderLog {
    std::function<void(const std::string&)> warning;
    std::function<void(const std::string&)> verbose;  ///< null when not verbose
};

/// @brief Validates, loads, renders and writes. Throws Error with the right kind; on any
/// failure no output (and no temporary) is left behind.
void runRender(RenderRequest request, const RenderLog& log);

}  // namespace vdbmarch
