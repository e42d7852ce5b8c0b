#pragma once
/// @file PreviewModuleApi.h
/// The preview stage lives in a module of its own (vdbmarch_preview.so) that vdbmarch
/// loads only when a preview or a colour config is asked for: OpenImageIO brings some 260
/// shared libraries, and a render without a preview, `info` and `--version` should not pay
/// for loading them. This is the table the module hands the loader (preview/Preview.cpp).
/// No exception crosses it: a failure comes back as a PreviewStatus.
#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/film/Image.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"

#include <string>
#include <vector>

namespace vdbmarch {

struct PreviewStatus {
    bool ok = true;
    ErrorKind kind = ErrorKind::Other;
    std::string message;
};

/// Bumped whenever a field below changes meaning, so a stale module is refused.
inline constexpr int kPreviewModuleAbi = 3;  // 2: DisplayConfig::exposure; 3: files, resolve builds the processor

struct PreviewModuleApi {
    int abi = kPreviewModuleAbi;
    // `bundled`: the loader's bundledConfigPath(), the config used when no other is named.
    // Every file the config's transforms name (FileTransform sources, resolved through its
    // search path and context; those not found are left out), for the loader's file guard
    // before OCIO opens any of them.
    void (*files)(const DisplayChoice& choice, const std::string& bundled, std::vector<std::string>& out,
                  PreviewStatus& status);
    // Also builds the display processor (reading every LUT it needs) and keeps it for write.
    void (*resolve)(const DisplayChoice& choice, const std::string& bundled, DisplayConfig& out,
                    PreviewStatus& status);
    void (*listDisplays)(const DisplayChoice& choice, const std::string& bundled, std::string& out,
                         PreviewStatus& status);
    void (*extensions)(std::vector<std::string>& out);
    void (*write)(const std::string& path, const Image& image, const DisplayConfig& config,
                  const std::string& shownPath, PreviewStatus& status);
    void (*describe)(const std::string& bundled, std::string& out);
};

}  // namespace vdbmarch

/// The module's one exported symbol.
extern "C" const vdbmarch::PreviewModuleApi* vdbmarch_preview_module();
