#pragma once
/// @file Lanes.h
/// The arithmetic a camera ray repeats at every sample — trilinear blends and e^−x — over
/// kLanes samples at once in SIMD, for the batched steps of integrator/RayMarcher.h. Each
/// lane does the scalar code's IEEE operations in its order (the same inline bodies:
/// Trilinear.h, ExpNeg.h; no fused multiply-add: CMakeLists.txt), so a lane's bits are the
/// scalar result's on every instruction set. The set is picked once per process: the
/// widest the CPU has, or a narrower one named by VDBMARCH_SIMD (tests force each).
#include <cstdint>

namespace vdbmarch::lanes {

inline constexpr int kLanes = 8;

/// The instruction sets the kernels are built for, narrowest first.
enum class Level : std::uint8_t { Baseline, Avx2, Avx512 };

/// @brief Its name: "x86-64" (SSE2), "avx2", "avx512" (VDBMARCH_SIMD takes these).
const char* levelName(Level level);

/// Inputs of kLanes trilinear blends, lane-minor: corner c of lane i is v[c][i] (the
/// corner order of trilinear()), its fractions f[0..2][i].
struct TrilinearIn {
    alignas(64) float v[8][kLanes];
    alignas(64) double f[3][kLanes];
};

struct Kernels {
    Level level;
    /// out[i] = trilinear(corners of lane i, fractions of lane i).
    void (*trilinear)(const TrilinearIn& in, double* out);
    /// kept[i], absorbed[i] = keptAndAbsorbed(x[i]).
    void (*keptAbsorbed)(const double* x, double* kept, double* absorbed);
    /// out[i] = expNeg(x[i]).
    void (*expNeg)(const double* x, double* out);
};

/// @brief The kernels of this process's level (chosen on first call, then fixed).
const Kernels& kernels();

/// @brief The kernels of one level, if this CPU runs it (tests compare levels).
const Kernels* kernelsFor(Level level);

}  // namespace vdbmarch::lanes
