#pragma once
/// @file Preview.h
/// The display stage: an 8-bit picture for eyes, through OpenColorIO's display/view.
#include "vdbmarch/film/Image.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch {

struct DisplayConfig {
    std::string configPath;  ///< the .ocio file
    std::string display;     ///< e.g. "sRGB"
    std::string view;        ///< e.g. "Standard"
};

/// @brief $OCIO when set and non-empty, else vdbmarch's bundled config, with that
/// config's default display and view; throws Error (Other) if it cannot be loaded.
DisplayConfig resolveDisplayConfig();

/// @brief The preview extensions vdbmarch accepts (".png", ".jpg", ".jpeg", ".tif",
/// ".tiff") for which this OpenImageIO build has a writer.
const std::vector<std::string>& previewExtensions();

/// @brief Whether `path`'s extension (any case) is one of previewExtensions().
bool hasPreviewExtension(const std::string& path);

/// @brief Bytes writePreview allocates for a width x height image: float RGB for OCIO and
/// the 8-bit copy (15 bytes a pixel).
std::uint64_t previewBytes(int width, int height);

/// @brief Applies scene_linear -> display/view to the premultiplied RGB as it is
/// (composited over black), drops alpha, rounds to 8 bits and writes `path` in the
/// format its extension names (PNG, JPEG, TIFF...).
/// Messages name `shownPath` (default: `path`), e.g. the target of a hidden temporary.
/// @note Throws Error (Other) if the config fails to load, outputError if writing fails.
void writePreview(const std::string& path, const Image& image, const DisplayConfig& config,
                  const std::string& shownPath = {});

/// @brief One line naming the OCIO version, config, display and view, for --help and -v;
/// never throws (a load failure is described in the line instead).
std::string describeDisplayConfig();

}  // namespace vdbmarch
