/// @file Preview.cpp
/// The loader side of the preview stage: OCIO and OIIO are reached only through the
/// preview module (PreviewModuleApi.h), opened the first time a preview, a colour config
/// or the list of preview formats is needed.
#include "vdbmarch/pipeline/io/preview/Preview.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/GuardedFile.h"
#include "vdbmarch/pipeline/io/preview/module/PreviewModuleApi.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <mutex>

namespace vdbmarch {
namespace {

/// The folder of the running executable (never a compiled-in path, so an install can move).
std::filesystem::path executableFolder() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::canonical("/proc/self/exe", ec);
    return ec ? std::filesystem::path() : exe.parent_path();
}

/// `relative` under `<bin>/..` (an install under any prefix) or `<bin>` (the build tree).
std::string besideExecutable(const char* relative) {
    const std::filesystem::path bin = executableFolder();
    if (bin.empty()) return "";
    std::error_code ec;
    for (const auto& root : {bin.parent_path(), bin}) {
        const std::filesystem::path p = root / relative;
        if (std::filesystem::is_regular_file(p, ec)) return p.string();
    }
    return "";
}

const PreviewModuleApi& loadModule() {
    static std::once_flag once;
    static const PreviewModuleApi* api = nullptr;
    static std::string failure;
    std::call_once(once, [] {
        const std::string path = besideExecutable(kPreviewModule);
        if (path.empty()) {
            failure = std::string("vdbmarch's preview module is not beside the executable (") + kPreviewModule +
                      " next to or above its folder); reinstall vdbmarch";
            return;
        }
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            const char* why = dlerror();
            failure = "cannot load vdbmarch's preview module '" + path + "': " + singleLine(why ? why : "unknown");
            return;
        }
        using Entry = const PreviewModuleApi* (*)();
        const auto entry = reinterpret_cast<Entry>(dlsym(handle, "vdbmarch_preview_module"));
        const PreviewModuleApi* table = entry ? entry() : nullptr;
        if (!table || table->abi != kPreviewModuleAbi) {
            failure = "vdbmarch's preview module '" + path + "' is of another vdbmarch build; reinstall vdbmarch";
            return;
        }
        api = table;  // kept loaded for the process's life
    });
    if (!api) throw Error(ErrorKind::Other, failure);
    return *api;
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
