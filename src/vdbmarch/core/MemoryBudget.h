#pragma once
/// @file MemoryBudget.h
/// The one memory budget of a render: every large allocation (film, preview buffers,
/// dense copy, light cache) is estimated before it is made and refused when over it.
#include <cstdint>
#include <string>

namespace vdbmarch {

/// @brief The environment variable that overrides the budget: bytes, or a number with a
/// binary suffix K, M, G or T (e.g. "512M", "8G").
inline constexpr const char* kMemoryBudgetEnv = "VDBMARCH_MEMORY_BUDGET";

/// @brief Bytes one render may allocate in large buffers: $VDBMARCH_MEMORY_BUDGET when set
/// and non-empty, else half of the smaller of physical RAM and the address-space limit
/// (`ulimit -v`). Throws a usageError naming the variable when its value is malformed.
std::uint64_t memoryBudgetBytes();

/// @brief Whether `bytes` more fit the budget next to `alreadyCounted` bytes (no overflow).
bool fitsMemoryBudget(std::uint64_t bytes, std::uint64_t alreadyCounted = 0);

/// @brief E.g. "3.000 GiB (3221225472 bytes)" or "2.000 MiB (2097152 bytes)": rounded and
/// exact, so that a message is both readable and precise.
std::string describeBytes(std::uint64_t bytes);

/// @brief "<what> needs X, over the memory budget of Y (set VDBMARCH_MEMORY_BUDGET to
/// change it)": the one wording of every refusal, whatever its exit code.
std::string overBudgetMessage(const std::string& what, std::uint64_t bytes);

}  // namespace vdbmarch
