/// @file Ceiling.cpp
/// The ceiling of a camera sample on this CPU, outside the engine: trilinear lookups in a
/// pool of padded 9³ bricks (the layout of engine/field/BrickPool.h) at random points of a
/// working set swept from one hot brick (L1) to DRAM, scalar (the engine's double formula
/// of field/Trilinear.h) and 8 lanes of AVX2 (float, gathers, FMA); one exp() scalar (libm)
/// and 8 lanes (a polynomial); and the composite a cached camera sample needs: two lookups
/// (density, the light cache's τ) and one exp. README.md here gives the figures.
#include <benchmark/benchmark.h>
#include <immintrin.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "vdbmarch/engine/field/Trilinear.h"

// The AVX2 functions below are compiled for AVX2 alone (target attributes) and run only
// where the CPU has it; GCC warns that their __m256 arguments change the ABI, which no
// caller outside this file sees.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace {

constexpr int kSide = 9, kValues = kSide * kSide * kSide, kPoints = 1 << 14;
constexpr int kSy = kSide, kSx = kSide * kSide;

/// N bricks of random values and kPoints random points in them (SoA: the brick's first
/// value, the point's coordinates inside the brick, in [0, 8)): each lookup finds its
/// cell and fractions from the point, as the engine does, but not its brick (the engine
/// finds a brick once per brick entered).
struct WorkingSet {
    std::vector<float> values;
    std::vector<std::int32_t> brick;
    std::vector<double> x, y, z;
    explicit WorkingSet(int bricks)
        : values(std::size_t(bricks) * kValues), brick(kPoints), x(kPoints), y(kPoints), z(kPoints) {
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        std::uniform_real_distribution<double> c(0.0, 8.0);
        for (float& v : values) v = u(rng);
        for (int n = 0; n < kPoints; ++n) {
            brick[n] = int(rng() % std::uint64_t(bricks)) * kValues;
            x[n] = c(rng);
            y[n] = c(rng);
            z[n] = c(rng);
        }
    }
};

double lookupScalar(const WorkingSet& w, int n) {
    const double x = w.x[n], y = w.y[n], z = w.z[n];
    const int i = vdbmarch::floorInt(x), j = vdbmarch::floorInt(y), k = vdbmarch::floorInt(z);
    const float* d = &w.values[std::size_t(w.brick[n] + (i * kSide + j) * kSide + k)];
    const float v[8] = {d[0], d[1], d[kSy], d[kSy + 1], d[kSx], d[kSx + 1], d[kSx + kSy], d[kSx + kSy + 1]};
    return vdbmarch::trilinear(v, x - i, y - j, z - k);
}

__attribute__((target("avx2,fma"))) __m256 lerp8(__m256 a, __m256 b, __m256 t) {
    return _mm256_fmadd_ps(_mm256_sub_ps(b, a), t, a);
}

__attribute__((target("avx2,fma"))) __m256 gather8(const float* p, __m256i idx, int off) {
    return _mm256_i32gather_ps(p, _mm256_add_epi32(idx, _mm256_set1_epi32(off)), 4);
}

/// Trilinear at points n … n + 7 in 8 lanes (float fractions: the lanes' coordinates in
/// the brick are in [0, 8), exact enough in float for a ceiling).
__attribute__((target("avx2,fma"))) __m256 lookupAvx2(const WorkingSet& w, int n) {
    auto coords = [&](const std::vector<double>& c) __attribute__((target("avx2,fma"))) {
        const __m128 lo = _mm256_cvtpd_ps(_mm256_loadu_pd(&c[std::size_t(n)]));
        const __m128 hi = _mm256_cvtpd_ps(_mm256_loadu_pd(&c[std::size_t(n) + 4]));
        return _mm256_insertf128_ps(_mm256_castps128_ps256(lo), hi, 1);
    };
    const __m256 x = coords(w.x), y = coords(w.y), z = coords(w.z);
    const __m256 ix = _mm256_floor_ps(x), iy = _mm256_floor_ps(y), iz = _mm256_floor_ps(z);
    const __m256 fx = _mm256_sub_ps(x, ix), fy = _mm256_sub_ps(y, iy), fz = _mm256_sub_ps(z, iz);
    const __m256 cell = _mm256_fmadd_ps(_mm256_fmadd_ps(ix, _mm256_set1_ps(kSide), iy), _mm256_set1_ps(kSide), iz);
    const __m256i idx = _mm256_add_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(&w.brick[std::size_t(n)])),
                                         _mm256_cvtps_epi32(cell));
    const float* p = w.values.data();
    auto at = [&](int off) __attribute__((target("avx2,fma"))) { return gather8(p, idx, off); };
    const __m256 z00 = lerp8(at(0), at(1), fz), z01 = lerp8(at(kSy), at(kSy + 1), fz);
    const __m256 z10 = lerp8(at(kSx), at(kSx + 1), fz), z11 = lerp8(at(kSx + kSy), at(kSx + kSy + 1), fz);
    return lerp8(lerp8(z00, z01, fy), lerp8(z10, z11, fy), fx);
}

/// e^x for x ≤ 0 in 8 lanes: 2^(x·log2 e) split into 2^i · 2^f, 2^f by a degree-6
/// polynomial (relative error ≈ 1e-7, float's own).
__attribute__((target("avx2,fma"))) __m256 exp8(__m256 x) {
    const __m256 t = _mm256_max_ps(_mm256_mul_ps(x, _mm256_set1_ps(1.44269504f)), _mm256_set1_ps(-126.0f));
    const __m256 i = _mm256_floor_ps(t), f = _mm256_sub_ps(t, i);
    __m256 p = _mm256_set1_ps(1.535336188e-4f);
    for (const float c : {1.339887440e-3f, 9.618437357e-3f, 5.550332471e-2f, 2.402264791e-1f, 6.931472028e-1f, 1.0f})
        p = _mm256_fmadd_ps(p, f, _mm256_set1_ps(c));
    const __m256i e = _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(i), _mm256_set1_epi32(127)), 23);
    return _mm256_mul_ps(p, _mm256_castsi256_ps(e));
}

bool hasAvx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }

void finish(benchmark::State& state, int bricks) {
    state.SetItemsProcessed(std::int64_t(state.iterations()) * kPoints);
    state.counters["working_set_KiB"] = double(bricks) * kValues * sizeof(float) / 1024.0;
    state.counters["Msamples_per_s"] = benchmark::Counter(double(state.iterations()) * kPoints / 1e6, benchmark::Counter::kIsRate);
}

void BM_CeilingTrilinearScalar(benchmark::State& state) {
    const WorkingSet w(int(state.range(0)));
    for (auto _ : state) {
        double sum = 0;
        for (int n = 0; n < kPoints; ++n) sum += lookupScalar(w, n);
        benchmark::DoNotOptimize(sum);
    }
    finish(state, int(state.range(0)));
}

__attribute__((target("avx2,fma"))) void trilinearAvx2(benchmark::State& state) {
    const WorkingSet w(int(state.range(0)));
    for (auto _ : state) {
        __m256 sum = _mm256_setzero_ps();
        for (int n = 0; n < kPoints; n += 8) sum = _mm256_add_ps(sum, lookupAvx2(w, n));
        benchmark::DoNotOptimize(sum);
    }
    finish(state, int(state.range(0)));
}

void BM_CeilingTrilinearAvx2(benchmark::State& state) {
    if (!hasAvx2()) return state.SkipWithError("no AVX2 on this CPU");
    trilinearAvx2(state);
}

void BM_CeilingExpScalar(benchmark::State& state) {
    std::vector<double> x(kPoints);
    std::mt19937_64 rng(3);
    for (double& v : x) v = -8.0 * double(rng() >> 11) * 0x1.0p-53;
    for (auto _ : state) {
        double sum = 0;
        for (const double v : x) sum += std::exp(v);
        benchmark::DoNotOptimize(sum);
    }
    finish(state, 0);
}

__attribute__((target("avx2,fma"))) void expAvx2(benchmark::State& state) {
    std::vector<float> x(kPoints);
    std::mt19937_64 rng(3);
    for (float& v : x) v = -8.0f * float(double(rng() >> 11) * 0x1.0p-53);
    for (auto _ : state) {
        __m256 sum = _mm256_setzero_ps();
        for (int n = 0; n < kPoints; n += 8) sum = _mm256_add_ps(sum, exp8(_mm256_loadu_ps(&x[std::size_t(n)])));
        benchmark::DoNotOptimize(sum);
    }
    finish(state, 0);
}

void BM_CeilingExpAvx2(benchmark::State& state) {
    if (!hasAvx2()) return state.SkipWithError("no AVX2 on this CPU");
    expAvx2(state);
}

/// A cached camera sample: density, the cache's τ (a second lookup, another brick) and
/// one exp of their product, accumulated as the marcher does (L += T·a·(1 − e^−τ)·T_l).
void BM_CeilingCameraSampleScalar(benchmark::State& state) {
    const WorkingSet w(int(state.range(0)));
    for (auto _ : state) {
        double L = 0, T = 1;
        for (int n = 0; n < kPoints; ++n) {
            const double d = lookupScalar(w, n), tau = lookupScalar(w, kPoints - 1 - n);
            const double kept = std::exp(-0.01 * d - tau);
            L += T * (1 - kept);
            T *= 0.999;
        }
        benchmark::DoNotOptimize(L);
    }
    finish(state, int(state.range(0)));
}

__attribute__((target("avx2,fma"))) void cameraSampleAvx2(benchmark::State& state) {
    const WorkingSet w(int(state.range(0)));
    for (auto _ : state) {
        __m256 L = _mm256_setzero_ps(), T = _mm256_set1_ps(1.0f);
        for (int n = 0; n < kPoints; n += 8) {
            const __m256 d = lookupAvx2(w, n), tau = lookupAvx2(w, (n + kPoints / 2) % kPoints);
            const __m256 kept = exp8(_mm256_fnmadd_ps(d, _mm256_set1_ps(0.01f), _mm256_sub_ps(_mm256_setzero_ps(), tau)));
            L = _mm256_fmadd_ps(T, _mm256_sub_ps(_mm256_set1_ps(1.0f), kept), L);
            T = _mm256_mul_ps(T, _mm256_set1_ps(0.999f));
        }
        benchmark::DoNotOptimize(L);
    }
    finish(state, int(state.range(0)));
}

void BM_CeilingCameraSampleAvx2(benchmark::State& state) {
    if (!hasAvx2()) return state.SkipWithError("no AVX2 on this CPU");
    cameraSampleAvx2(state);
}

// Working sets of 1 brick (2.8 KiB, L1) to 32768 (91 MiB, DRAM).
void workingSets(benchmark::internal::Benchmark* b) {
    for (const int bricks : {1, 8, 64, 512, 4096, 32768}) b->Arg(bricks);
}

}  // namespace

BENCHMARK(BM_CeilingTrilinearScalar)->Apply(workingSets);
BENCHMARK(BM_CeilingTrilinearAvx2)->Apply(workingSets);
BENCHMARK(BM_CeilingExpScalar);
BENCHMARK(BM_CeilingExpAvx2);
BENCHMARK(BM_CeilingCameraSampleScalar)->Apply(workingSets);
BENCHMARK(BM_CeilingCameraSampleAvx2)->Apply(workingSets);
