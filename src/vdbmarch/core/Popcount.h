#pragma once
/// @file Popcount.h
/// Set bits of a 64-bit word, for the rank tables of the traversals.
#include <cstdint>

namespace vdbmarch {

/// @brief The bit trick, not __builtin_popcountll: without -mpopcnt (not in the x86-64
/// baseline Debian builds for) that is a libgcc call on the walks' inner loops.
inline std::uint32_t popcount64(std::uint64_t x) {
    x = x - ((x >> 1) & 0x5555555555555555ull);
    x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
    x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
    return std::uint32_t((x * 0x0101010101010101ull) >> 56);
}

}  // namespace vdbmarch
