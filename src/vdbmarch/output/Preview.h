#pragma once
/// @file Preview.h
/// The display stage: an 8-bit picture for eyes, through OpenColorIO's display/view.
#include "vdbmarch/film/Image.h"

#include <string>

namespace vdbmarch {

struct DisplayConfig {
    std::string configPath;  ///< the .ocio file
    std::string display;     ///< e.g. "sRGB"
    std::string view;        ///< e.g. "Standard"
};

/// @brief $OCIO when set and non-empty, else vdbmarch's bundled config, with that
/// config's default display and view; throws Error (Other) if it cannot be loaded.
DisplayConfig resolveDisplayConfig();

/// @brief Applies scene_linear -> display/view to the premultiplied RGB as it is
/// (composited over black), drops alpha, rounds to 8 bits and writes `path` in the
/// format its extension names (PNG, JPEG, TIFF...).
/// @note Throws Error (Other) if the config fails to load, outputError if writing fails.
void writePreview(const std::string& path, const Image& image, const DisplayConfig& config);

/// @brief One line naming the OCIO version, config, display and view, for --help and -v;
/// never throws (a load failure is described in the line instead).
std::string describeDisplayConfig();

}  // namespace vdbmarch
