#pragma once
/// @file Preview.h
/// The display stage: an 8-bit picture for eyes, through OpenColorIO's display/view.
#include "vdbmarch/engine/film/Image.h"

#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch {

struct DisplayConfig {
    std::string configPath;  ///< the .ocio file
    std::string display;     ///< e.g. "sRGB"
    std::string view;        ///< e.g. "Standard"
    double exposure = 0;     ///< stops: the linear RGB is scaled by 2^exposure before the view
};

/// What the user asked for; empty fields take the defaults.
struct DisplayChoice {
    std::string config;   ///< --ocio: a config file (else $OCIO, else the bundled config)
    std::string display;  ///< --display (else the config's default display)
    std::string view;     ///< --view (else the display's default view)
    double exposure = 0;  ///< --exposure, in stops (the preview only; the EXR is never scaled)
};

/// Where the bundled config lies relative to the executable: `<bin>/../share/vdbmarch`
/// (an install under any prefix) or `<bin>/share/vdbmarch` (the build tree).
inline constexpr const char* kBundledConfig = "share/vdbmarch/ocio/config.ocio";
/// The preview module (OCIO + OIIO, PreviewModuleApi.h), found the same way.
inline constexpr const char* kPreviewModule = "lib/vdbmarch/vdbmarch_preview.so";

/// @brief vdbmarch's own config, found beside the running executable (never a path
/// compiled in, so an install can move); "" when neither place holds it.
std::string bundledConfigPath();

/// @brief The config (--ocio, else $OCIO when set and non-empty, else the bundled one)
/// with the chosen or default display and view. A --ocio or $OCIO that does not load
/// (or is a FIFO or a device: the file guard refuses it before OCIO opens it), and a
/// display or view the config lacks, are usageErrors listing what it offers; a missing
/// or broken bundled config, or a missing preview module, is Error (Other).
DisplayConfig resolveDisplayConfig(const DisplayChoice& choice = {});

/// @brief The displays of that config and the views of each, defaults marked, one per
/// line: what --list-displays prints.
std::string listDisplays(const DisplayChoice& choice = {});

/// @brief Loads the preview module now; Error (Other) naming what is missing when it
/// cannot be (an install without lib/vdbmarch/vdbmarch_preview.so renders EXRs only).
void requirePreviewModule();

/// @brief The preview extensions vdbmarch accepts (".png", ".jpg", ".jpeg", ".tif",
/// ".tiff") for which this OpenImageIO build has a writer; none without the module.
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
