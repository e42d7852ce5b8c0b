#include "vdbmarch/pipeline/io/DistinctFiles.h"

#include <fmt/format.h>
#include <sys/stat.h>

#include <filesystem>
#include <map>
#include <utility>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/GuardedFile.h"

namespace vdbmarch {
namespace {

struct Seen {
    std::map<std::string, const NamedFile*> byName;
    std::map<std::pair<dev_t, ino_t>, const NamedFile*> byInode;

    /// The earlier file `f` is, if any; records it otherwise.
    const NamedFile* claim(const NamedFile& f, bool record) {
        const std::string name = normalisedPath(f.path);
        if (auto it = byName.find(name); it != byName.end()) return it->second;
        struct stat st {};
        const bool exists = ::stat(f.path.c_str(), &st) == 0;
        if (exists)
            if (auto it = byInode.find({st.st_dev, st.st_ino}); it != byInode.end()) return it->second;
        if (record) {
            byName.emplace(name, &f);
            if (exists) byInode.emplace(std::make_pair(st.st_dev, st.st_ino), &f);
        }
        return nullptr;
    }
};

}  // namespace

// weakly_canonical: the path itself when it cannot be resolved (the writers then name the problem).
std::string normalisedPath(const std::string& path) {
    std::error_code ec;
    const std::filesystem::path absolute = std::filesystem::absolute(path, ec);
    if (ec) return path;
    const std::filesystem::path resolved = std::filesystem::weakly_canonical(absolute, ec);
    return (ec ? absolute.lexically_normal() : resolved).string();
}

void requireDistinctFiles(const std::vector<NamedFile>& outputs, const std::vector<NamedFile>& inputs) {
    Seen seen;
    for (const NamedFile& in : inputs)
        if (!in.path.empty()) seen.claim(in, true);
    const auto isInput = [&](const NamedFile* f) { return !inputs.empty() && f >= &inputs.front() && f <= &inputs.back(); };
    for (const NamedFile& out : outputs) {
        if (out.path.empty()) continue;
        if (const NamedFile* earlier = seen.claim(out, true))
            throw usageError(fmt::format("{} '{}' is the same file as {} '{}': {}", out.role, shownPath(out.path),
                                         earlier->role, shownPath(earlier->path),
                                         isInput(earlier) ? "a run never writes over a file it reads"
                                                          : "every file a run writes must be a file of its own"));
    }
}

}  // namespace vdbmarch
