/// @file Preview.cpp
/// The loader side of the preview stage: OCIO and OIIO are reached only through the
/// preview module (PreviewModuleApi.h), opened the first time a preview, a colour config
/// or the list of preview formats is needed.
#include "vdbmarch/pipeline/io/preview/Preview.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/GuardedFile.h"
#include "vdbmarch/pipeline/io/preview/module/PreviewModuleApi.h"
#include "vdbmarch/pipeline/modules/ModuleLoader.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>

namespace vdbmarch {
namespace {

const PreviewModuleApi& loadModule() {
    return *static_cast<const PreviewModuleApi*>(
        openModuleTable(kPreviewModule, "vdbmarch_preview_module", "preview module", kPreviewModuleAbi));
}

/// The config OCIO would open and whose setting it is: "--ocio", "$OCIO" or "" (the
/// bundled one, the install's).
struct ConfigChoice {
    std::string path, origin;
};

ConfigChoice configChoice(const DisplayChoice& choice) {
    const char* env = std::getenv("OCIO");
    if (!choice.config.empty()) return {choice.config, "--ocio"};
    if (env && *env) return {env, "$OCIO"};
    return {bundledConfigPath(), ""};
}

/// A file OCIO is about to read that the guard refuses: the user's setting is a usage
/// error naming it, the bundled config's an error of the install.
[[noreturn]] void refuse(const ConfigChoice& config, const std::string& message) {
    if (!config.origin.empty()) throw usageError(config.origin + ": " + message);
    throw Error(ErrorKind::Other, message);
}

/// What `path` is when that would hang or swamp OCIO's reader — not a regular file (a
/// FIFO, a device, a folder) or over `maxBytes` — else "": a file that is missing or
/// unreadable can only fail, and OCIO's own message names it.
std::string hazardOf(const std::string& path, std::uint64_t maxBytes) {
    GuardedInput file(path);
    // The guard words what a file *is* as "is …" ("is a FIFO or pipe, not a regular file").
    if (!file.ok()) return file.problem().rfind("is ", 0) == 0 ? file.problem() : "";
    if (file.size() > maxBytes)
        return "is " + std::to_string(file.size()) + " bytes, over the limit of " + std::to_string(maxBytes);
    return "";
}

/// Every config OCIO would open passes the file guard first: a FIFO or a device named as
/// the config would hang OCIO's reader. A missing file is left to OCIO's own message.
void guardConfig(const ConfigChoice& config) {
    constexpr std::uint64_t kMaxConfigBytes = 64ull << 20;  // configs are kilobytes; LUTs are files of their own
    if (config.path.empty()) return;
    if (const std::string hazard = hazardOf(config.path, kMaxConfigBytes); !hazard.empty())
        refuse(config, guardMessage("OCIO config", config.path, hazard));
}

/// And so does every file its transforms name (LUTs, CDLs), before any is opened: a FIFO
/// would hang OCIO after the render, a link to /dev/zero would grow without bound. Only
/// those hazards are refused here, in whichever colour space: a LUT that is missing,
/// unreadable or malformed can only fail, and does so when the display processor is built
/// (before the volume is read) if the chosen view uses it, and not at all otherwise.
void guardReferencedFiles(const ConfigChoice& config, const std::vector<std::string>& files) {
    constexpr std::uint64_t kMaxLutBytes = 1ull << 30;  // a 65^3 float cube as text is ~10 MB
    for (const std::string& f : files)
        if (const std::string hazard = hazardOf(f, kMaxLutBytes); !hazard.empty())
            refuse(config, guardMessage("OCIO config '" + shownPath(config.path) + "': its file", f, hazard));
}

void check(const PreviewStatus& status) {
    if (!status.ok) throw Error(status.kind, status.message);
}

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

}  // namespace

std::string bundledConfigPath() { return besideExecutable(kBundledConfig); }

void requirePreviewModule() { loadModule(); }

const std::vector<std::string>& previewExtensions() {
    static const std::vector<std::string> supported = [] {
        std::vector<std::string> out;
        try {
            loadModule().extensions(out);
        } catch (const Error&) {
            // No module, no preview formats: every --preview is then refused by name.
        }
        return out;
    }();
    return supported;
}

bool hasPreviewExtension(const std::string& path) {
    const auto& exts = previewExtensions();
    return std::find(exts.begin(), exts.end(), lowerExtension(path)) != exts.end();
}

std::uint64_t previewBytes(int width, int height) {
    return std::uint64_t(std::max(width, 0)) * std::uint64_t(std::max(height, 0)) *
           (3 * sizeof(float) + 3 * sizeof(std::uint8_t));
}

DisplayConfig resolveDisplayConfig(const DisplayChoice& choice) {
    DisplayConfig out;
    PreviewStatus status;
    const ConfigChoice config = configChoice(choice);
    guardConfig(config);
    std::vector<std::string> files;
    loadModule().files(choice, bundledConfigPath(), files, status);
    check(status);
    guardReferencedFiles(config, files);
    loadModule().resolve(choice, bundledConfigPath(), out, status);
    check(status);
    out.exposure = choice.exposure;
    return out;
}

std::string listDisplays(const DisplayChoice& choice) {
    std::string out;
    PreviewStatus status;
    guardConfig(configChoice(choice));
    loadModule().listDisplays(choice, bundledConfigPath(), out, status);
    check(status);
    return out;
}

void writePreview(const std::string& path, const Image& image, const DisplayConfig& config,
                  const std::string& shownPath) {
    PreviewStatus status;
    loadModule().write(path, image, config, shownPath, status);
    check(status);
}

std::string describeDisplayConfig() {
    try {
        std::string out;
        guardConfig(configChoice({}));
        loadModule().describe(bundledConfigPath(), out);
        return out;
    } catch (const std::exception& e) {
        return std::string("OCIO unusable: ") + e.what();
    }
}

}  // namespace vdbmarch
