#pragma once
/// @file Saturating.h
/// Size arithmetic that cannot wrap: products and sums of byte and element counts clamp
/// at UINT64_MAX, which every budget check then refuses (issue #5: a 2⁶⁶-point lattice
/// once wrapped to 0 and "fitted").
#include <cstdint>
#include <limits>

namespace vdbmarch {

/// @brief The saturated value: "at least this much", over any budget.
inline constexpr std::uint64_t kSaturated = std::numeric_limits<std::uint64_t>::max();

/// @brief a × b, or kSaturated when the product does not fit in 64 bits.
inline constexpr std::uint64_t saturatingMul(std::uint64_t a, std::uint64_t b) {
    return (a != 0 && b > kSaturated / a) ? kSaturated : a * b;
}

/// @brief a + b, or kSaturated when the sum does not fit in 64 bits.
inline constexpr std::uint64_t saturatingAdd(std::uint64_t a, std::uint64_t b) {
    return b > kSaturated - a ? kSaturated : a + b;
}

}  // namespace vdbmarch
