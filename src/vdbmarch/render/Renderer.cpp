#include "vdbmarch/render/Renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/medium/DenseMedium.h"
#include "vdbmarch/medium/SparseMedium.h"
#include "vdbmarch/render/Camera.h"
#include "vdbmarch/render/LightCache.h"
#include "vdbmarch/render/RayMarcher.h"

namespace vdbmarch {

namespace {

constexpr int kTile = 16;

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

template <class MediumT>
void renderTiles(const MediumT& medium, const MarchParams& params, const Camera& camera, int spp, int threads,
                 Image& image, RenderStats& stats) {
    const int w = camera.width(), h = camera.height();
    const int tilesX = (w + kTile - 1) / kTile, tilesY = (h + kTile - 1) / kTile;
    int rows, cols;
    strata(spp, rows, cols);
    const bool opaque = maxComponent(params.background) > 0;
    std::atomic<std::uint64_t> samples{0}, shadowSamples{0};

    auto body = [&](const tbb::blocked_range<int>& range) {
        // Thread-local state per task: an accessor and span buffers, never shared.
        RayMarcher<MediumT> marcher(medium, params);
        for (int tile = range.begin(); tile != range.end(); ++tile) {
            const int x0 = (tile % tilesX) * kTile, y0 = (tile / tilesX) * kTile;
            for (int j = y0; j < std::min(y0 + kTile, h); ++j)
                for (int i = x0; i < std::min(x0 + kTile, w); ++i) {
                    double sum[4] = {0, 0, 0, 0};
                    const std::uint64_t pixel = std::uint64_t(j) * w + i;
                    for (int s = 0; s < spp; ++s) {
                        const double px = i + ((s % cols) + 0.5) / cols, py = j + ((s / cols) + 0.5) / rows;
                        const Radiance r = marcher.radiance(camera.eye(), camera.direction(px, py),
                                                            SampleKey{pixel, std::uint32_t(s)});
                        for (int c = 0; c < 3; ++c) sum[c] += r.L[c] + r.T[c] * params.background[c];
                        sum[3] += opaque ? 1.0 : 1.0 - (r.T[0] + r.T[1] + r.T[2]) / 3.0;
                    }
                    float* out = image.pixel(i, j);
                    for (int c = 0; c < 4; ++c) out[c] = static_cast<float>(sum[c] / spp);
                }
        }
        samples += marcher.counters().samples;
        shadowSamples += marcher.counters().shadowSamples;
    };
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1), body); });
    stats.samples = samples;
    stats.shadowSamples = shadowSamples;
    stats.cameraRays = std::uint64_t(w) * h * spp;
}

/// Marches the light cache with the same medium, traversal and shadow rules as exact
/// shadow rays; each lattice point gets its own hashed offset.
template <class MediumT>
void buildLightCache(const MediumT& medium, const MarchParams& params, LightCache& cache) {
    cache.build(params.geometry, params.lights.size(), [&] {
        auto marcher = std::make_shared<RayMarcher<MediumT>>(medium, params);
        return [marcher, &params](const Vec3& p, std::size_t l, std::size_t n) {
            const double u = hashUniform(params.seed, n, 0, shadowStream(-1, int(l)));
            return marcher->shadowDepth(p, params.lights[l], u);
        };
    });
}

/// Builds the light cache when asked (its size was checked against the memory budget
/// before the dense copy, in renderScene), then renders the tiles.
template <class MediumT>
void renderFrame(const MediumT& medium, MarchParams& params, const Camera& camera, const Scene& scene,
                 int threads, Image& image, RenderStats& stats) {
    LightCache cache;
    if (scene.render.light_cache && !params.lights.empty()) {
        const auto start = std::chrono::steady_clock::now();
        tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
        arena.execute([&] { buildLightCache(medium, params, cache); });
        stats.lightCacheSeconds = secondsSince(start);
        stats.lightCacheBytes = LightCache::bytesFor(params.geometry, params.lights.size());
        params.lightCache = &cache;
    }
    const auto start = std::chrono::steady_clock::now();
    renderTiles(medium, params, camera, scene.render.spp, threads, image, stats);
    stats.renderSeconds = secondsSince(start);
    params.lightCache = nullptr;
}

}  // namespace

void strata(int spp, int& rows, int& columns) {
    rows = 1;
    for (int a = 1; std::int64_t(a) * a <= spp; ++a)
        if (spp % a == 0) rows = a;
    columns = spp / rows;
}

RenderOutput renderScene(Scene& scene, const SparseMedium& medium, const RenderOptions& options) {
    RenderOutput out;
    const Camera camera = Camera::resolve(scene.camera, medium.geometry());
    out.worldToCamera = camera.worldToCamera();
    out.worldToNDC = camera.worldToNDC();
    out.image = Image(camera.width(), camera.height());
    MarchParams params = MarchParams::fromScene(scene, medium.geometry());

    // Index boxes near the int32 limits: the samplers read two lattice points past [a, b].
    if (const std::string why = medium.geometry().indexRangeProblem(); !why.empty())
        throw inputError(fmt::format("{}: grid '{}': {}; such a grid cannot be rendered", scene.vdb, scene.grid, why));
    // Every large allocation is estimated before any is made: the light cache first (it
    // is refused whatever the traversal), then the dense copy beside it.
    std::uint64_t cacheBytes = 0;
    if (scene.render.light_cache && !params.lights.empty()) {
        cacheBytes = LightCache::bytesFor(params.geometry, params.lights.size());
        if (!fitsMemoryBudget(cacheBytes)) {
            const auto d = params.geometry.latticeDims();
            throw usageError(overBudgetMessage(fmt::format("--light-cache: {} light(s) over {}x{}x{} lattice points",
                                                           params.lights.size(), d[0], d[1], d[2]),
                                               cacheBytes));
        }
    }
    out.stats.traversal = chooseTraversal(medium.geometry(), scene.render.traversal, cacheBytes);
    if (out.stats.traversal.dense) {
        const auto setup = std::chrono::steady_clock::now();
        tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
        std::unique_ptr<DenseMedium> dense;
        arena.execute([&] { dense = densify(medium); });
        out.stats.setupSeconds = secondsSince(setup);
        renderFrame(*dense, params, camera, scene, options.threads, out.image, out.stats);
    } else {
        renderFrame(medium, params, camera, scene, options.threads, out.image, out.stats);
    }
    return out;
}

}  // namespace vdbmarch
