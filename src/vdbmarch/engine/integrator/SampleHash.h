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

/// @brief A shadow ray's stream: two words, so that every (step, light) pair has its own.
/// `extra` is 0 for the one-word streams of the first 255 lights (hashed exactly as they
/// always were) and non-zero otherwise (hashed with one more mixing round).
struct ShadowStream {
    std::uint64_t id = 0;
    std::uint64_t extra = 0;
    bool operator==(const ShadowStream& o) const { return id == o.id && extra == o.extra; }
    bool operator<(const ShadowStream& o) const { return id < o.id || (id == o.id && extra < o.extra); }
};

/// Lights whose shadow streams keep the historical one-word encoding.
inline constexpr int kOneWordStreamLights = 255;

/// @brief The stream of the shadow ray toward light `light` (≥ 0) from camera-ray step
/// `k` (≥ −1; −1 is the light cache's lattice point). Injective over all such (k, light):
/// - light < 255 and k + 1 < 2⁵⁶: {(k + 1)·2⁸ + light + 1, 0}, today's bits, which the
///   `lattice` estimator's images depend on (the low byte 1..255 is the light);
/// - otherwise: {k + 1, light + 1 + 2⁶³}, never with extra 0, and (k + 1, light + 1)
///   recoverable from it. No cap on lights or steps is needed for uniqueness, and no
///   shadow stream is the camera ray's stream 0 (a one-word id has a non-zero low byte).
inline ShadowStream shadowStream(std::int64_t k, int light) {
    const std::uint64_t step = std::uint64_t(k + 1);
    if (light < kOneWordStreamLights && step < (std::uint64_t(1) << 56))
        return {(step << 8) | std::uint64_t(light + 1), 0};
    return {step, (std::uint64_t(light) + 1) | (std::uint64_t(1) << 63)};
}

/// @brief hashUniform for a shadow stream: bit for bit the one-word hash when extra is 0.
inline double hashUniform(std::uint32_t seed, std::uint64_t pixel, std::uint32_t sample, const ShadowStream& stream) {
    if (stream.extra == 0) return hashUniform(seed, pixel, sample, stream.id);
    std::uint64_t h = mix64(std::uint64_t(seed) ^ 0x5bd1e9955bd1e995ull);
    h = mix64(h ^ pixel);
    h = mix64(h ^ sample);
    h = mix64(h ^ stream.id);
    h = mix64(h ^ stream.extra);
    return double(h >> 11) * 0x1.0p-53;
}

}  // namespace vdbmarch
