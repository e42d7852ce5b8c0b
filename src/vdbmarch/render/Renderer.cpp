#include "vdbmarch/render/Renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>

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
        if (done < mTotal) {  // the last item's report is finish()'s
            report(done);
            mReported.store(true, std::memory_order_relaxed);
        }
        mBusy.store(false, std::memory_order_release);
    }

    /// @brief `n` more items done, without a report (a task's remainder as it ends).
    void count(std::uint64_t n) { mDone.fetch_add(n, std::memory_order_relaxed); }

    /// @brief After the phase, from the calling thread: the closing report at done = total,
    /// if the phase made any report (a short phase reports nothing at all).
    void finish() {
        if (mCallback && mReported.load(std::memory_order_relaxed)) report(mTotal);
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
        p.total = mTotal;
        p.elapsedSeconds = double(elapsedNs()) * 1e-9;
        p.etaSeconds = done > 0 ? p.elapsedSeconds * double(mTotal - done) / double(done) : -1.0;
        (*mCallback)(p);
    }

    const std::function<void(const RenderProgress&)>* mCallback;
    RenderProgress::Phase mPhase;
    std::uint64_t mTotal;
    std::int64_t mInterval;
    std::chrono::steady_clock::time_point mStart;
    std::atomic<std::int64_t> mNext;
    std::atomic<std::uint64_t> mDone{0};
    std::atomic<bool> mBusy{false}, mReported{false};
};

template <class MediumT>
void renderTiles(const MediumT& medium, const MarchParams& params, const Camera& camera, int spp,
                 const RenderOptions& options, Image& image, RenderStats& stats) {
    const int w = camera.width(), h = camera.height();
    const int tilesX = (w + kTile - 1) / kTile, tilesY = (h + kTile - 1) / kTile;
    int rows, cols;
    strata(spp, rows, cols);
    const bool opaque = maxComponent(params.background) > 0;
    std::atomic<std::uint64_t> samples{0}, shadowSamples{0};
    ProgressMeter meter(options, RenderProgress::Phase::Tiles, std::uint64_t(tilesX) * tilesY);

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
    stats.cameraRays = std::uint64_t(w) * h * spp;
}

/// Marches the light cache with the same medium, traversal and shadow rules as exact
/// shadow rays; each lattice point gets its own hashed offset. Progress counts lattice
/// points (per light): a task adds its count at the end of each z line of the lattice
/// (LightCache's rows) or every kCacheBatch points, whichever comes first, and whatever
/// is left when it ends.
template <class MediumT>
void buildLightCache(const MediumT& medium, const MarchParams& params, const RenderOptions& options,
                     LightCache& cache) {
    constexpr std::uint64_t kCacheBatch = 256;
    const std::size_t lineLength = std::size_t(std::max<std::int64_t>(params.geometry.latticeDims()[2], 1));
    ProgressMeter meter(options, RenderProgress::Phase::LightCache,
                        params.geometry.densePointCount() * params.lights.size());
    struct Task {
        RayMarcher<MediumT> marcher;
        ProgressMeter& meter;
        std::uint64_t pending = 0;
        Task(const MediumT& m, const MarchParams& p, ProgressMeter& pm) : marcher(m, p), meter(pm) {}
        ~Task() { meter.count(pending); }
        Task(const Task&) = delete;
        Task& operator=(const Task&) = delete;
    };
    cache.build(params.geometry, params.lights.size(), [&] {
        auto task = std::make_shared<Task>(medium, params, meter);
        return [task, &params, lineLength](const Vec3& p, std::size_t l, std::size_t n) {
            const double u = hashUniform(params.seed, n, 0, shadowStream(-1, int(l)));
            const double depth = task->marcher.shadowDepth(p, params.lights[l], u);
            if (task->meter.active() && (++task->pending == kCacheBatch || (n + 1) % lineLength == 0)) {
                task->meter.add(task->pending);
                task->pending = 0;
            }
            return depth;
        };
    });
    meter.finish();
}

/// Builds the light cache when asked (its size was checked against the memory budget
/// before the dense copy, in renderScene), then renders the tiles.
template <class MediumT>
void renderFrame(const MediumT& medium, MarchParams& params, const Camera& camera, const Scene& scene,
                 const RenderOptions& options, Image& image, RenderStats& stats) {
    LightCache cache;
    if (scene.render.light_cache && !params.lights.empty()) {
        const auto start = std::chrono::steady_clock::now();
        tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
        arena.execute([&] { buildLightCache(medium, params, options, cache); });
        stats.lightCacheSeconds = secondsSince(start);
        stats.lightCacheBytes = LightCache::bytesFor(params.geometry, params.lights.size());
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
        renderFrame(*dense, params, camera, scene, options, out.image, out.stats);
    } else {
        renderFrame(medium, params, camera, scene, options, out.image, out.stats);
    }
    return out;
}

}  // namespace vdbmarch
