#include "vdbmarch/core/Lanes.h"

#include <cstdlib>
#include <cstring>

namespace vdbmarch::lanes {

// Each level's kernels (lanes/Lanes<Level>.cpp, one LaneBodies.h each).
#define VDBMARCH_LANE_KERNELS(ns)                                    \
    namespace ns {                                                   \
    void trilinear(const TrilinearIn& in, double* out);              \
    void keptAbsorbed(const double* x, double* kept, double* absorbed); \
    void expNeg(const double* x, double* out);                       \
    }
VDBMARCH_LANE_KERNELS(baseline)
VDBMARCH_LANE_KERNELS(avx2)
VDBMARCH_LANE_KERNELS(avx512)
#undef VDBMARCH_LANE_KERNELS

namespace {

constexpr Kernels kAll[] = {
    {Level::Baseline, baseline::trilinear, baseline::keptAbsorbed, baseline::expNeg},
    {Level::Avx2, avx2::trilinear, avx2::keptAbsorbed, avx2::expNeg},
    {Level::Avx512, avx512::trilinear, avx512::keptAbsorbed, avx512::expNeg},
};
constexpr const char* kNames[] = {"x86-64", "avx2", "avx512"};

bool cpuRuns(Level level) {
    switch (level) {
    case Level::Baseline: return true;
    case Level::Avx2: return __builtin_cpu_supports("avx2");
    case Level::Avx512:
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq");
    }
    return false;
}

/// The widest level the CPU runs, capped by VDBMARCH_SIMD where it names a level (a name
/// it does not know caps nothing: the variable is for tests and diagnosis, `-v` says which ran).
Level chooseLevel() {
    int cap = int(Level::Avx512);
    if (const char* want = std::getenv("VDBMARCH_SIMD"))
        for (int l = 0; l <= int(Level::Avx512); ++l)
            if (std::strcmp(want, kNames[l]) == 0) cap = l;
    for (int l = cap; l > 0; --l)
        if (cpuRuns(Level(l))) return Level(l);
    return Level::Baseline;
}

}  // namespace

const char* levelName(Level level) { return kNames[int(level)]; }

const Kernels* kernelsFor(Level level) { return cpuRuns(level) ? &kAll[int(level)] : nullptr; }

const Kernels& kernels() {
    static const Kernels& chosen = kAll[int(chooseLevel())];
    return chosen;
}

}  // namespace vdbmarch::lanes
