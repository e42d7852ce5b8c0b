#include "vdbmarch/pipeline/modules/ModuleLoader.h"

#include <dlfcn.h>

#include <filesystem>
#include <map>
#include <mutex>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {

namespace {

std::filesystem::path executableFolder() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::canonical("/proc/self/exe", ec);
    return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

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

namespace {

const void* openOnce(const char* relative, const char* entry, const char* what, int abi) {
    const std::string path = besideExecutable(relative);
    if (path.empty())
        throw Error(ErrorKind::Other, std::string("vdbmarch's ") + what + " is not beside the executable (" + relative +
                                          " next to or above its folder); reinstall vdbmarch");
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* why = dlerror();
        throw Error(ErrorKind::Other,
                    "cannot load vdbmarch's " + std::string(what) + " '" + path + "': " + singleLine(why ? why : "unknown"));
    }
    using Entry = const void* (*)();
    const auto fn = reinterpret_cast<Entry>(dlsym(handle, entry));
    const void* table = fn ? fn() : nullptr;
    // Every table is a standard-layout struct whose first member is its `int abi`.
    if (!table || *static_cast<const int*>(table) != abi)
        throw Error(ErrorKind::Other, "vdbmarch's " + std::string(what) + " '" + path +
                                          "' is of another vdbmarch build; reinstall vdbmarch");
    return table;
}

}  // namespace

const void* openModuleTable(const char* relative, const char* entry, const char* what, int abi) {
    // Opened once per process; a failure is remembered, so every later call reports the same line.
    struct Outcome {
        const void* table = nullptr;
        std::string failure;
    };
    static std::mutex mutex;
    static std::map<std::string, Outcome> opened;
    const std::lock_guard<std::mutex> lock(mutex);
    auto [at, first] = opened.try_emplace(relative);
    if (first) {
        try {
            at->second.table = openOnce(relative, entry, what, abi);
        } catch (const Error& e) {
            at->second.failure = e.what();
        }
    }
    if (!at->second.table) throw Error(ErrorKind::Other, at->second.failure);
    return at->second.table;
}

}  // namespace vdbmarch
