#pragma once
/// @file DistinctFiles.h
/// Every file one run writes is a file of its own: `-o o.exr --deep ./o.exr` would leave
/// the deep file where the image was asked for. Two paths name the same file when their
/// normalised absolute forms agree (symbolic links and `..` resolved as the file system
/// does) or, where both exist, when they are one inode (hard links).
#include <string>
#include <vector>

namespace vdbmarch {

/// A path a run touches, with the flag or role that named it ("-o", "--deep", "the input").
struct NamedFile {
    std::string role;
    std::string path;
};

/// @brief Throws usageError "<role> '<path>' is the same file as <role> '<path>'" for the
/// first file of `outputs` that is another output or one of `inputs` (inputs may be one
/// file among themselves, e.g. a still input rendered for every frame). Empty paths are
/// skipped. Runs before any work; costs one stat and one path resolution a file.
void requireDistinctFiles(const std::vector<NamedFile>& outputs, const std::vector<NamedFile>& inputs = {});

/// @brief `path` as requireDistinctFiles compares it: absolute, symbolic links and `..`
/// resolved through the folders that exist, lexically normal beyond them.
std::string normalisedPath(const std::string& path);

}  // namespace vdbmarch
