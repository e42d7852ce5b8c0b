#include "vdbmarch/engine/frame/Renderer.h"

#include "vdbmarch/engine/EngineError.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <cmath>
#include <functional>
#include <memory>

#include <fmt/format.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/core/Saturating.h"
#include "vdbmarch/engine/field/openvdb/BrickCover.h"
#include "vdbmarch/engine/field/dense/DenseMedium.h"
#include "vdbmarch/engine/field/openvdb/SparseMedium.h"
#include "vdbmarch/engine/film/Camera.h"
#include "vdbmarch/engine/transmittance/SparseLightCache.h"
#include "vdbmarch/engine/integrator/RayMarcher.h"

namespace vdbmarch {

namespace {

constexpr int kTile = 16;

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// Counts the finished work of one phase and calls RenderOptions::progress when the interval
/// has elapsed, from the worker that just finished something: the one whose compare-exchange
/// moves the next report time forward reports, and a report still running makes the others
/// skip theirs, so the callback never runs twice at once. No polling thread; it only counts,
/// so pixels cannot depend on it.
class ProgressMeter {
public:
    ProgressMeter(const RenderOptions& options, RenderProgress::Phase phase, std::uint64_t total)
        : mCallback(options.progress ? &options.progress : nullptr), mPhase(phase), mTotal(total),
          mInterval(intervalNs(options.progressInterval)), mStart(std::chrono::steady_clock::now()),
          mNext(mInterval) {}

    bool active() const { return mCallback != nullptr; }

    /// @brief `n` more items done; reports if the interval has elapsed.
    void add(std::uint64_t n) {
        if (!mCallback) return;
        mDone.fetch_add(n, std::memory_order_relaxed);
        const std::int64_t now = elapsedNs();
        std::int64_t next = mNext.load(std::memory_order_relaxed);
        if (now < next || !mNext.compare_exchange_strong(next, now + mInterval, std::memory_order_relaxed)) return;
        if (mBusy.exchange(true, std::memory_order_acquire)) return;
        // Read under the busy flag, so successive reports never go backwards.
        const std::uint64_t done = mDone.load(std::memory_order_relaxed);
        if (done < mTotal.load(std::memory_order_relaxed)) {  // the last item's report is finish()'s
            report(done);
            mReported.store(true, std::memory_order_relaxed);
        }
        mBusy.store(false, std::memory_order_release);
    }

    /// @brief Raises the total to `total` if larger: a phase that plans its work as it goes.
    void raiseTotal(std::uint64_t total) {
        std::uint64_t t = mTotal.load(std::memory_order_relaxed);
        while (t < total && !mTotal.compare_exchange_weak(t, total, std::memory_order_relaxed)) {
        }
    }

    /// @brief `n` more items done, without a report (a task's remainder as it ends).
    void count(std::uint64_t n) { mDone.fetch_add(n, std::memory_order_relaxed); }

    /// @brief After the phase, from the calling thread: the closing report at done = total,
    /// if the phase made any report (a short phase reports nothing at all). A phase that
    /// planned more than it did gives its real total.
    void finish(std::uint64_t total = 0) {
        if (total > 0) mTotal.store(total, std::memory_order_relaxed);
        if (mCallback && mReported.load(std::memory_order_relaxed)) report(mTotal.load(std::memory_order_relaxed));
    }

private:
    static std::int64_t intervalNs(double seconds) {
        if (!(seconds > 0)) return 0;
        return std::int64_t(std::min(seconds, 1e9) * 1e9);
    }
    std::int64_t elapsedNs() const {
        return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - mStart).count();
    }
    void report(std::uint64_t done) const {
        RenderProgress p;
        p.phase = mPhase;
        p.done = done;
        p.total = std::max(mTotal.load(std::memory_order_relaxed), done);
        p.elapsedSeconds = double(elapsedNs()) * 1e-9;
        p.etaSeconds = done > 0 ? p.elapsedSeconds * double(p.total - done) / double(done) : -1.0;
        (*mCallback)(p);
    }

    const std::function<void(const RenderProgress&)>* mCallback;
    RenderProgress::Phase mPhase;
    std::atomic<std::uint64_t> mTotal;
    std::int64_t mInterval;
    std::chrono::steady_clock::time_point mStart;
    std::atomic<std::int64_t> mNext;
    std::atomic<std::uint64_t> mDone{0};
    std::atomic<bool> mBusy{false}, mReported{false};
};

template <class MediumT>
void renderTiles(const MediumT& medium, const MarchParams& params, const Camera& camera, int spp,
                 const RenderOptions& options, Image& image, RenderStats& stats) {
    // Tiles of the window; a pixel's samples depend on its place in the frame only.
    const int w = camera.width();
    const int wx = image.x, wy = image.y, ww = image.width, wh = image.height;
    const int tilesX = (ww + kTile - 1) / kTile, tilesY = (wh + kTile - 1) / kTile;
    int rows, cols;
    strata(spp, rows, cols);
    const bool opaque = maxComponent(params.background) > 0;
    std::atomic<std::uint64_t> samples{0}, shadowSamples{0};
    ProgressMeter meter(options, RenderProgress::Phase::Tiles, std::uint64_t(tilesX) * tilesY);

    auto body = [&](const tbb::blocked_range<int>& range) {
        // Thread-local state per task: an accessor and span buffers, never shared.
        RayMarcher<MediumT> marcher(medium, params);
        for (int tile = range.begin(); tile != range.end(); ++tile) {
            const int x0 = wx + (tile % tilesX) * kTile, y0 = wy + (tile / tilesX) * kTile;
            for (int j = y0; j < std::min(y0 + kTile, wy + wh); ++j)
                for (int i = x0; i < std::min(x0 + kTile, wx + ww); ++i) {
                    double sum[4] = {0, 0, 0, 0};
                    const std::uint64_t pixel = std::uint64_t(j) * w + i;
                    for (int s = 0; s < spp; ++s) {
                        const double px = i + ((s % cols) + 0.5) / cols, py = j + ((s / cols) + 0.5) / rows;
                        const Radiance r = marcher.radiance(camera.eye(), camera.direction(px, py),
                                                            SampleKey{pixel, std::uint32_t(s)});
                        for (int c = 0; c < 3; ++c) sum[c] += r.L[c] + r.T[c] * params.background[c];
                        sum[3] += opaque ? 1.0 : 1.0 - (r.T[0] + r.T[1] + r.T[2]) / 3.0;
                    }
                    float* out = image.pixel(i - wx, j - wy);
                    for (int c = 0; c < 4; ++c) out[c] = static_cast<float>(sum[c] / spp);
                }
            meter.add(1);
        }
        samples += marcher.counters().samples;
        shadowSamples += marcher.counters().shadowSamples;
    };
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1), body); });
    meter.finish();
    stats.samples = samples;
    stats.shadowSamples = shadowSamples;
    stats.cameraRays = std::uint64_t(ww) * wh * spp;
}

/// The light cache's near field over `medium` (trilinear only: with nearest
/// interpolation the medium has no trilinear cells for it to integrate).
template <class MediumT>
SparseLightCache::NearFieldFactory nearFieldFor(const MediumT& medium, const MarchParams& params) {
    if (params.geometry.interpolation == Interpolation::Nearest) return {};
    return [&medium, &params] {
        return [sampler = medium.sampler(), &params](const Vec3& x, std::size_t l, Vec3& exit) mutable {
            return cellDepth(sampler, x, params.lights[l].dirIndex, params.densityScale, exit);
        };
    };
}

/// Builds the light cache from exact shadow rays through the same medium and traversal
/// the frame renders with. Progress counts shadow rays; the total grows as each level of
/// refinement plans its rays.
template <class MediumT>
void buildLightCache(const MediumT& medium, const MarchParams& params, const RenderOptions& options,
                     std::vector<BrickOrigin> bricks, SparseLightCache::Settings settings, SparseLightCache& cache) {
    ProgressMeter meter(options, RenderProgress::Phase::LightCache, bricks.size() * params.lights.size() * 8);
    std::uint64_t reported = 0;
    std::mutex reportedMutex;
    // A cell is steep where the density's range over its corners could bend τ_l inside it
    // by more than the tolerance: 1D interpolation error ≤ f''·L²/8 with f'' = ∂_l d ≤
    // √3·range / h and a chord L ≤ √3·h (h the longest voxel edge), times σt,max.
    double h = 0;
    for (int c = 0; c < 3; ++c)
        h = std::max(h, length(Vec3(params.geometry.indexToWorld.m[0][c], params.geometry.indexToWorld.m[1][c],
                                    params.geometry.indexToWorld.m[2][c])));
    const double steepRange =
        settings.tolerance / (3.0 * std::sqrt(3.0) / 8.0 * settings.sigmaTMax * params.densityScale * h);
    auto steepCells = [&](const BrickOrigin& b, std::vector<BrickOrigin>& cells) {
        auto sampler = medium.sampler();
        float v[8];
        for (int i = 0; i < 8; ++i)
            for (int j = 0; j < 8; ++j)
                for (int k = 0; k < 8; ++k) {
                    sampler.corners(b[0] + i, b[1] + j, b[2] + k, v);
                    const auto [lo, hi] = std::minmax_element(v, v + 8);
                    if (double(*hi) - double(*lo) > steepRange) cells.push_back({{b[0] + i, b[1] + j, b[2] + k}});
                }
    };
    cache.build(
        std::move(bricks), params.lights.size(), settings,
        [&] {
            auto marcher = std::make_shared<RayMarcher<MediumT>>(medium, params);
            return [marcher, &params](const Vec3& p, std::size_t l) {
                return marcher->shadowDepth(p, params.lights[l], 0.0);
            };
        },
        steepCells,
        [&](std::uint64_t done, std::uint64_t planned) {
            if (!meter.active()) return;
            meter.raiseTotal(planned);
            std::lock_guard<std::mutex> lock(reportedMutex);  // turn running totals into increments
            if (done > reported) {
                meter.add(done - reported);
                reported = done;
            }
        },
        nearFieldFor(medium, params));
    meter.finish(std::max<std::uint64_t>(cache.stats().shadowRays, 1));
}

/// Shadow rays a brick would take per light under exact shadow rays: the camera samples
/// inside it, from its footprint in pixels at the medium's distance times spp, and the
/// samples along a cube's mean chord (2/3 of its edge) at the camera step.
double exactRaysPerBrick(const Camera& camera, const MarchParams& p, int spp) {
    Vec3 lo, hi;
    p.geometry.worldBounds(lo, hi);
    const double dist = std::max(length(0.5 * (lo + hi) - camera.eye()), 1e-300);
    const double edge = 8 * p.geometry.voxelSize;
    const double pixels = std::pow(edge / (dist * camera.pixelAngle()), 2.0);
    return pixels * spp * (2.0 / 3.0) * edge / p.h;
}

/// Builds the light cache when the scene resolved to one, then renders the tiles.
template <class MediumT>
void renderFrame(const MediumT& medium, MarchParams& params, const Camera& camera, const RenderSettings& scene,
                 const RenderOptions& options, std::vector<BrickOrigin>* bricks,
                 const SparseLightCache::Settings& settings, Image& image, RenderStats& stats) {
    SparseLightCache cache;
    if (bricks) {
        const auto start = std::chrono::steady_clock::now();
        tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
        arena.execute([&] { buildLightCache(medium, params, options, std::move(*bricks), settings, cache); });
        stats.lightCacheSeconds = secondsSince(start);
        stats.lightCache = cache.stats();
        params.lightCache = &cache;
    }
    const auto start = std::chrono::steady_clock::now();
    renderTiles(medium, params, camera, scene.render.spp, options, image, stats);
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

RenderOutput renderImage(RenderSettings& scene, const SparseMedium& medium, const RenderOptions& options) {
    RenderOutput out;
    const Camera camera = Camera::resolve(scene.camera, medium.geometry());
    out.worldToCamera = camera.worldToCamera();
    out.worldToNDC = camera.worldToNDC();
    const PixelWindow window = options.window.resolve(camera.width(), camera.height());
    out.image = Image(window.x0, window.y0, window.width(), window.height(), camera.width(), camera.height());
    MarchParams params = MarchParams::fromSettings(scene, medium.geometry());

    // Index boxes near the int32 limits: the samplers read two lattice points past [a, b].
    if (const std::string why = medium.geometry().indexRangeProblem(); !why.empty())
        throw EngineError(ErrorKind::Input, EngineProblem::GridIndexRange, why);
    // Every large allocation is estimated before any is made: the light cache's bricks
    // first, then the dense copy beside them. The cache itself stays within the budget by
    // leaving bricks to exact shadow rays.
    std::uint64_t cacheBytes = 0;
    const bool wantCache = scene.render.light_cache != LightCacheMode::Off && !params.lights.empty();
    if (scene.render.light_cache == LightCacheMode::On && params.shadowEstimator != ShadowEstimator::Exact)
        throw EngineError(ErrorKind::Usage, EngineProblem::LightCacheWithoutExact,
                          "the light cache approximates the exact shadow estimator");
    std::vector<BrickOrigin> bricks;
    bool cache = false;
    SparseLightCache::Settings cacheSettings;
    cacheSettings.sigmaTMax = maxComponent(params.sigmaT);
    cacheSettings.budgetBytes = memoryBudgetBytes();
    if (wantCache && params.shadowEstimator == ShadowEstimator::Exact) {
        const std::uint64_t bound = densityBrickBound(medium.grid().tree());
        // A brick's list entry and a light's coarsest grid (8 values) per brick and light.
        cacheBytes = saturatingMul(bound, saturatingAdd(sizeof(BrickOrigin) + 8, saturatingMul(params.lights.size(), 48)));
        const bool fits = fitsMemoryBudget(cacheBytes);
        if (scene.render.light_cache == LightCacheMode::On && !fits)
            throw EngineError(ErrorKind::Usage, EngineProblem::LightCacheOverBudget,
                              overBudgetMessage(fmt::format("{} light(s) over up to {} bricks", params.lights.size(), bound),
                                                cacheBytes));
        // `on` refines wherever it can; `auto` only while a level costs less than exact
        // rays would, and not at all if even the coarsest does not.
        if (scene.render.light_cache == LightCacheMode::Auto)
            cacheSettings.exactRaysPerBrick = exactRaysPerBrick(camera, params, scene.render.spp);
        cache = fits && 2 * SparseLightCache::levelCost(3) <= cacheSettings.exactRaysPerBrick;
        if (cache) {
            tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
            arena.execute([&] { bricks = medium.bricks(); });
        } else {
            cacheBytes = 0;
        }
    }
    // `auto` stays in the scene (and so in the header): replayed, it decides alike, where
    // `on` would refine further. What it chose is in the stats.
    out.stats.traversal = chooseTraversal(medium.geometry(), scene.render.traversal, cacheBytes);
    if (out.stats.traversal.dense) {
        const auto setup = std::chrono::steady_clock::now();
        tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
        std::unique_ptr<DenseMedium> dense;
        arena.execute([&] { dense = densify(medium); });
        out.stats.setupSeconds = secondsSince(setup);
        renderFrame(*dense, params, camera, scene, options, cache ? &bricks : nullptr, cacheSettings, out.image, out.stats);
    } else {
        renderFrame(medium, params, camera, scene, options, cache ? &bricks : nullptr, cacheSettings, out.image, out.stats);
    }
    return out;
}

}  // namespace vdbmarch
