#pragma once
/// @file IsolatedRead.h
/// Runs OpenVDB's reader on an untrusted file in a forked child process under resource
/// limits, so that a fault inside the library (a heap overflow, an abort, a runaway
/// allocation or loop) ends as one Input error instead of taking the process down.
/// The child's stdout and stderr go nowhere: library warnings and sanitizer reports
/// never reach the user's terminal. See docs/robustness.md.
#include <cstdint>
#include <functional>
#include <string>

namespace vdbmarch {

struct VdbLayout;

/// @brief Limits for one isolated read.
struct ReadLimits {
    std::uint64_t memoryBytes = 0;  ///< address space the child may add to what it inherits (0: unlimited)
    double cpuSeconds = 60;         ///< RLIMIT_CPU of the child
    double wallSeconds = 120;       ///< the parent kills the child after this long
};

/// @brief Limits sized from the file: memory from the pre-read's bound of the largest
/// tree to be read (`memoryBound`), time from the file's size.
ReadLimits readLimitsFor(const VdbLayout& layout, std::uint64_t memoryBound);

/// @brief Runs `work` in a child process and returns the bytes it returned. An Error the
/// child throws is rethrown here with its kind and message; any other failure (another
/// exception, running out of its memory, a signal, a timeout) becomes an Input error
/// naming `path`. Inside the child, TBB runs on the calling thread only.
std::string runIsolated(const std::string& path, const ReadLimits& limits, const std::function<std::string()>& work);

}  // namespace vdbmarch
