#pragma once
/// @file SampleHash.h
/// Jitter offsets hashed from (seed, pixel, sample, stream) only, never from threads or
/// scheduling, so images are identical for any thread count (model.md §6).
#include <cstdint>

namespace vdbmarch {

/// @brief SplitMix64's finaliser: a strong 64-bit mix.
inline std::uint64_t mix64(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/// @brief A uniform offset in [0, 1). Stream 0 is the camera ray; shadow rays use
/// shadowStream(step, light).
inline double hashUniform(std::uint32_t seed, std::uint64_t pixel, std::uint32_t sample, std::uint64_t stream) {
    std::uint64_t h = mix64(std::uint64_t(seed) ^ 0x5bd1e9955bd1e995ull);
    h = mix64(h ^ pixel);
    h = mix64(h ^ sample);
    h = mix64(h ^ stream);
    return double(h >> 11) * 0x1.0p-53;
}

/// @brief The stream of the shadow ray toward light `light` from camera-ray step `k`.
inline std::uint64_t shadowStream(std::int64_t k, int light) {
    return (std::uint64_t(k + 1) << 8) ^ std::uint64_t(light + 1);
}

}  // namespace vdbmarch
