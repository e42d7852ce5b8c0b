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

/// Every config OCIO would open passes the file guard first: a FIFO or a device named as
/// the config would hang OCIO's reader. A missing file is left to OCIO's own message.
void guardConfig(const DisplayChoice& choice) {
    constexpr std::uint64_t kMaxConfigBytes = 64ull << 20;  // configs are kilobytes; LUTs are files of their own
    const char* env = std::getenv("OCIO");
    const bool fromFlag = !choice.config.empty(), fromEnv = !fromFlag && env && *env;
    const std::string path = fromFlag ? choice.config : fromEnv ? std::string(env) : bundledConfigPath();
    if (path.empty()) return;
    GuardedInput file(path);
    std::string problem = file.ok() ? "" : file.problem();
    if (file.ok() && file.size() > kMaxConfigBytes)
        problem = "is " + std::to_string(file.size()) + " bytes, over the limit of " + std::to_string(kMaxConfigBytes);
    if (problem.rfind("is ", 0) != 0) return;
    const std::string message = guardMessage("OCIO config", path, problem);
    if (fromFlag) throw usageError("--ocio: " + message);
    if (fromEnv) throw usageError("$OCIO: " + message);
    throw Error(ErrorKind::Other, message);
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
    guardConfig(choice);
    loadModule().resolve(choice, bundledConfigPath(), out, status);
    check(status);
    out.exposure = choice.exposure;
    return out;
}

std::string listDisplays(const DisplayChoice& choice) {
    std::string out;
    PreviewStatus status;
    guardConfig(choice);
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
        guardConfig({});
        loadModule().describe(bundledConfigPath(), out);
        return out;
    } catch (const std::exception& e) {
        return std::string("OCIO unusable: ") + e.what();
    }
}

}  // namespace vdbmarch
