// vdbmarch_bench_kernels: the engine's trilinear-sample rate per core on the sparse (HDDA)
// and the dense (DDA) path (issue 6 item 3). Every kernel is single-threaded; items are
// trilinear samples (cells read, for the exact shadow kernel). See README.md here.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "Media.h"
#include "vdbmarch/engine/transmittance/ExactOpticalDepth.h"

namespace vdbmarch::bench {
namespace {

constexpr std::size_t kCameraRays = 4096;
constexpr std::size_t kMaxPoints = std::size_t(1) << 20;
constexpr std::size_t kShadowRays = 4096;
constexpr std::uint64_t kSeed = 0x5eed'cafe'f00d'0001ULL;

struct Case {
    BenchMedium medium;
    RaySet rays;
};

void setRate(benchmark::State& state, const char* counter, std::uint64_t items, std::uint64_t perIteration) {
    state.SetItemsProcessed(std::int64_t(items));
    // kIsRate divides by the CPU time: a per-core figure even on a loaded machine.
    state.counters[counter] = benchmark::Counter(double(items) * 1e-6, benchmark::Counter::kIsRate);
    state.counters["per_iter"] = benchmark::Counter(double(perIteration));
}

/// 1. Camera rays as RayMarcher::radiance marches them, without lighting.
template <class MediumT>
void cameraSamples(benchmark::State& state, const MediumT& medium, const RaySet& rays) {
    auto sampler = medium.sampler();
    SpanList spans;
    std::uint64_t samples = 0, perIteration = 0;
    for (auto _ : state) {
        double sum = 0;
        std::uint64_t n = 0;
        for (const CameraRay& cr : rays.camera)
            n += marchCamera(medium, cr, spans, [&](const Vec3& x) { sum += sampler.density(x); });
        benchmark::DoNotOptimize(sum);
        samples += n;
        perIteration = n;
    }
    setRate(state, "Msamples_per_s", samples, perIteration);
}

/// 2. density() alone on the camera march's sample points, in ray order.
template <class MediumT>
void densityOnly(benchmark::State& state, const MediumT& medium, const RaySet& rays) {
    auto sampler = medium.sampler();
    for (auto _ : state) {
        double sum = 0;
        for (const Vec3& x : rays.points) sum += sampler.density(x);
        benchmark::DoNotOptimize(sum);
    }
    setRate(state, "Msamples_per_s", std::uint64_t(state.iterations()) * rays.points.size(), rays.points.size());
}

/// 3. The `exact` shadow estimator from inside points, as ShadowTracer::depth calls
/// it (coarse spans, clip to M), without early termination; items are cells read.
template <class MediumT>
void exactShadow(benchmark::State& state, const MediumT& medium, const RaySet& rays) {
    auto sampler = medium.sampler();
    const MediumGeometry& g = medium.geometry();
    SpanList spans;
    ExactDepthQuery q;
    q.pad = 1e-9;  // RayMarcher's kPad × voxel size; t counts voxels here
    q.nearest = g.interpolation == Interpolation::Nearest;
    std::uint64_t cells = 0, perIteration = 0;
    for (auto _ : state) {
        double sum = 0;
        std::uint64_t n = 0;
        for (const Ray& ray : rays.shadow) {
            double s0 = 0, s1 = std::numeric_limits<double>::infinity();
            if (!clipToBox(ray, g.boxLo, g.boxHi, s0, s1)) continue;
            medium.coarseSpans(ray, s0, s1, spans);
            q.s0 = s0;
            q.s1 = s1;
            sum += exactOpticalDepth(sampler, ray, spans, q, n);
        }
        benchmark::DoNotOptimize(sum);
        cells += n;
        perIteration = n;
    }
    setRate(state, "Mcells_per_s", cells, perIteration);
}

/// 4. Span finding alone (clip + spans()) for the camera rays: the per-ray overhead that
/// kernel 1 adds to kernel 2. Items are rays.
template <class MediumT>
void spansOnly(benchmark::State& state, const MediumT& medium, const RaySet& rays) {
    const MediumGeometry& g = medium.geometry();
    SpanList spans;
    std::uint64_t spanCount = 0;
    for (auto _ : state) {
        std::uint64_t n = 0;
        for (const CameraRay& cr : rays.camera) {
            double t0 = 0, t1 = std::numeric_limits<double>::infinity();
            if (!clipToBox(cr.ray, g.boxLo, g.boxHi, t0, t1)) continue;
            medium.spans(cr.ray, t0, t1, spans);
            n += spans.size();
        }
        benchmark::DoNotOptimize(n);
        spanCount = n;
    }
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(rays.camera.size()));
    state.counters["Mrays_per_s"] =
        benchmark::Counter(double(state.iterations()) * double(rays.camera.size()) * 1e-6, benchmark::Counter::kIsRate);
    state.counters["spans_per_ray"] = benchmark::Counter(double(spanCount) / double(rays.camera.size()));
}

template <class Fn>
void add(const std::string& name, Fn fn) {
    benchmark::RegisterBenchmark(name.c_str(), fn)->Unit(benchmark::kMillisecond);
}

void registerCase(const Case& c) {
    const SparseField& s = *c.medium.sparse;
    const DenseField& d = *c.medium.dense;
    const RaySet& r = c.rays;
    const std::string& m = c.medium.name;
    add("BM_SparseCameraSamples/" + m, [&s, &r](benchmark::State& st) { cameraSamples(st, s, r); });
    add("BM_DenseCameraSamples/" + m, [&d, &r](benchmark::State& st) { cameraSamples(st, d, r); });
    add("BM_SparseDensityOnly/" + m, [&s, &r](benchmark::State& st) { densityOnly(st, s, r); });
    add("BM_DenseDensityOnly/" + m, [&d, &r](benchmark::State& st) { densityOnly(st, d, r); });
    add("BM_SparseExactShadow/" + m, [&s, &r](benchmark::State& st) { exactShadow(st, s, r); });
    add("BM_DenseExactShadow/" + m, [&d, &r](benchmark::State& st) { exactShadow(st, d, r); });
    add("BM_SparseSpansOnly/" + m, [&s, &r](benchmark::State& st) { spansOnly(st, s, r); });
    add("BM_DenseSpansOnly/" + m, [&d, &r](benchmark::State& st) { spansOnly(st, d, r); });

    const MediumGeometry& g = s.geometry();
    benchmark::AddCustomContext(
        "medium." + m,
        fmt::format("{}; active index box [{},{},{}]..[{},{},{}], {} active voxels; {} camera rays, {} density "
                    "points, {} shadow rays, step {} voxel, seed {:#x}",
                    c.medium.source, g.activeLo[0], g.activeLo[1], g.activeLo[2], g.activeHi[0], g.activeHi[1],
                    g.activeHi[2], g.activeVoxels, r.camera.size(), r.points.size(), r.shadow.size(), kStepVoxels,
                    kSeed));
}

}  // namespace
}  // namespace vdbmarch::bench

int main(int argc, char** argv) {
    using namespace vdbmarch::bench;
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    std::vector<std::unique_ptr<Case>> cases;
    try {
        for (int which = 0; which < 2; ++which) {
            auto c = std::make_unique<Case>();
            c->medium = which == 0 ? loadSampleCloud() : makeDenseBlock(128);
            c->rays = makeRays(c->medium, kCameraRays, kMaxPoints, kShadowRays, kSeed);
            cases.push_back(std::move(c));
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vdbmarch_bench_kernels: %s\n", e.what());
        return 1;
    }
    for (const auto& c : cases) registerCase(*c);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
