#include "vdbmarch/pipeline/modules/ModuleLoader.h"

#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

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

std::string besideExecutable(const char* relative, std::string* problem) {
    const std::filesystem::path bin = executableFolder();
    if (bin.empty()) return "";
    for (const auto& root : {bin.parent_path(), bin}) {
        const std::string p = (root / relative).string();
        struct stat st {};
        int e = 0;
        if (::stat(p.c_str(), &st) != 0) e = errno;
        else if (!S_ISREG(st.st_mode)) continue;
        else if (::access(p.c_str(), R_OK) != 0) e = errno;
        else return p;
        // There but out of reach (a build tree in a home folder others cannot enter, a
        // file of mode 0600): say so, rather than that it is missing.
        if (problem && problem->empty() && (e == EACCES || e == EPERM))
            *problem = "'" + p + "' cannot be read: " + std::strerror(e);
    }
    return "";
}

namespace {

const void* openOnce(const char* relative, const char* entry, const char* what, int abi) {
    std::string unreadable;
    const std::string path = besideExecutable(relative, &unreadable);
    if (path.empty() && !unreadable.empty())
        throw Error(ErrorKind::Other, std::string("vdbmarch's ") + what + " " + unreadable +
                                          " (the user running vdbmarch needs read access to its install)");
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
