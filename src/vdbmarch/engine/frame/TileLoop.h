#pragma once
/// @file TileLoop.h
/// The parallel loop over a window's tiles (Tiles.h): one ray marcher per task, the stratified
/// samples of model.md §4 per pixel, background and alpha composited (model.md §5) into
/// the film's beauty channels, found by name, the layers asked for and, with deep output,
/// each pixel's deep samples handed over a band of rows at a time (model.md §9).
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#include "vdbmarch/engine/film/Camera.h"
#include "vdbmarch/engine/film/DeepPixel.h"
#include "vdbmarch/engine/film/Image.h"
#include "vdbmarch/engine/film/LayerPixel.h"
#include "vdbmarch/engine/frame/Progress.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/engine/frame/Tiles.h"
#include "vdbmarch/engine/frame/WorkerArena.h"
#include "vdbmarch/engine/integrator/RayMarcher.h"

namespace vdbmarch {

/// @brief The tiles of one band (each with per-pixel counts and samples in its own
/// row-major order) as rows of the window: x0 and width of the window, rows from y0.
template <class DeepTileT>
void gatherBand(const std::vector<DeepTileT>& tiles, int x0, int y0, int width, int rows, int tileSize,
                DeepBand& out) {
    out.x = x0;
    out.y = y0;
    out.width = width;
    out.rows = rows;
    out.counts.clear();
    out.samples.clear();
    std::vector<std::size_t> offset(tiles.size(), 0);  // next sample of each tile
    for (int r = 0; r < rows; ++r)
        for (std::size_t t = 0; t < tiles.size(); ++t) {
            const int tw = std::min(tileSize, width - int(t) * tileSize);
            for (int i = 0; i < tw; ++i) {
                const std::uint32_t n = tiles[t].counts[std::size_t(r * tw + i)];
                out.counts.push_back(n);
                out.samples.insert(out.samples.end(), tiles[t].samples.begin() + std::ptrdiff_t(offset[t]),
                                   tiles[t].samples.begin() + std::ptrdiff_t(offset[t] + n));
                offset[t] += n;
            }
        }
}

/// A window cut into square tiles (Tiles.h), numbered row by row.
struct TileGrid {
    int x = 0, y = 0, width = 0, height = 0;  ///< the window in frame pixels
    int tilesX = 0, tilesY = 0;
    TileGrid(const Image& image)  // NOLINT: the film's window
        : x(image.x), y(image.y), width(image.width), height(image.height),
          tilesX((image.width + kTileSize - 1) / kTileSize), tilesY((image.height + kTileSize - 1) / kTileSize) {}
    int count() const { return tilesX * tilesY; }
    /// @brief Tile t's pixels [x0, x1) × [y0, y1).
    void box(int t, int& x0, int& y0, int& x1, int& y1) const {
        x0 = x + (t % tilesX) * kTileSize;
        y0 = y + (t / tilesX) * kTileSize;
        x1 = std::min(x0 + kTileSize, x + width);
        y1 = std::min(y0 + kTileSize, y + height);
    }
};

/// @brief What each tile weighs for the progress display: what five of its rays (its
/// corners and centre) cost a probe marcher, in samples and shadow samples, plus one per
/// ray — the first tiles of a cloud are often empty sky, so counting tiles alike would
/// promise an ETA far too short. The probes' own marchers: no pixel depends on them.
template <class MakeMarcher>
std::vector<std::uint64_t> tileWork(MakeMarcher& makeMarcher, const TileGrid& grid, const Camera& camera, int spp,
                                    tbb::task_arena& arena) {
    std::vector<std::uint64_t> work(std::size_t(grid.count()));
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, grid.count(), 64), [&](const tbb::blocked_range<int>& r) {
            auto probe = makeMarcher();
            for (int tile = r.begin(); tile != r.end(); ++tile) {
                int x0, y0, x1, y1;
                grid.box(tile, x0, y0, x1, y1);
                const double xs[5] = {double(x0), double(x1), double(x0), double(x1), 0.5 * (x0 + x1)};
                const double ys[5] = {double(y0), double(y0), double(y1), double(y1), 0.5 * (y0 + y1)};
                const MarchCounters before = probe.counters();
                for (int k = 0; k < 5; ++k)
                    probe.radiance(camera.eye(), camera.direction(xs[k], ys[k]),
                                   SampleKey{std::uint64_t(y0) * camera.width() + std::uint64_t(x0), std::uint32_t(k)});
                const MarchCounters after = probe.counters();
                const double perRay =
                    double(after.samples - before.samples + after.shadowSamples - before.shadowSamples) / 5;
                work[std::size_t(tile)] = std::uint64_t(double(x1 - x0) * double(y1 - y0) * spp * (1 + perRay));
            }
        });
    });
    return work;
}

/// A tile's deep samples (model.md §9), per pixel in the tile's row-major order.
struct DeepTile {
    DeepPixel merger;
    std::vector<std::uint32_t> counts;
    std::vector<DeepSample> samples;
};

/// A frame's pixels: the stratified samples of model.md §4, background and alpha
/// (model.md §5) into the beauty's channels (found by name once per frame: the film may
/// hold more), the layers asked for and a deep pixel's strata.
template <class MarcherT>
class PixelLoop {
public:
    PixelLoop(const MarchParams& params, const Camera& camera, int spp, double deepOpacity, Image& image)
        : mParams(params), mCamera(camera), mSpp(spp), mDeepOpacity(deepOpacity), mImage(image),
          mOpaque(maxComponent(params.background) > 0) {
        strata(spp, mRows, mCols);
        for (int c = 0; c < 4; ++c) mChannel[c] = image.channelIndex(Image::beauty()[std::size_t(c)]);
    }

    /// @brief Frame pixel (i, j) with `marcher` (one per task), its layers into `layers`
    /// and, with deep output, its samples appended to `deep`.
    void render(MarcherT& marcher, LayerPixel& layers, DeepTile* deep, int i, int j) const {
        double sum[4] = {0, 0, 0, 0}, behind[3] = {0, 0, 0};
        const Rgb& bg = mParams.background;
        const std::uint64_t pixel = std::uint64_t(j) * mCamera.width() + i;
        if (layers.active()) layers.begin();
        if (deep) deep->merger.begin(mDeepOpacity);
        for (int s = 0; s < mSpp; ++s) {
            const double px = i + ((s % mCols) + 0.5) / mCols, py = j + ((s / mCols) + 0.5) / mRows;
            const Radiance r =
                marcher.radiance(mCamera.eye(), mCamera.direction(px, py), SampleKey{pixel, std::uint32_t(s)});
            for (int c = 0; c < 3; ++c) sum[c] += r.L[c] + r.T[c] * bg[c];
            sum[3] += mOpaque ? 1.0 : 1.0 - (r.T[0] + r.T[1] + r.T[2]) / 3.0;
            if (layers.active()) {
                // Layers of T alone (transmittance, background) need no split terms.
                if constexpr (MarcherT::kLayers) layers.add(marcher.sink().layers(), r.T);
                else layers.add(mNoTerms, r.T);
            }
            if constexpr (MarcherT::kDeep) {
                if (deep) {
                    deep->merger.addStratum(marcher.sink().segments());
                    for (int c = 0; c < 3; ++c) behind[c] += r.T[c] * bg[c];
                }
            }
        }
        float* out = mImage.pixel(i - mImage.x, j - mImage.y);
        for (int c = 0; c < 4; ++c) out[mChannel[c]] = static_cast<float>(sum[c] / mSpp);
        if (layers.active()) layers.write(out, mSpp);
        if (deep)
            deep->counts.push_back(
                deep->merger.finish(Rgb(behind[0] / mSpp, behind[1] / mSpp, behind[2] / mSpp), deep->samples));
    }

private:
    const MarchParams& mParams;
    const Camera& mCamera;
    int mSpp;
    double mDeepOpacity;
    Image& mImage;
    bool mOpaque;
    int mRows = 1, mCols = 1;
    int mChannel[4] = {};
    const RayLayers mNoTerms;
};

/// @brief Renders image's window of the frame with the marchers `makeMarcher()` returns,
/// one per task (a RayMarcher, whose sink says whether it keeps layers and deep
/// segments); a pixel's samples depend on its place in the frame only, never on the
/// tile, task or thread. `deepOpacity` > 0 with deep output, which streams: a band of
/// tiles at a time, handed over in row order, so that only one band's samples are ever
/// held (the budget counts one: RenderLimits).
template <class MakeMarcher>
void renderTiles(MakeMarcher&& makeMarcher, const MarchParams& params, double deepOpacity, const Camera& camera,
                 int spp, const RenderOptions& options, Image& image, RenderStats& stats) {
    using MarcherT = decltype(makeMarcher());
    const TileGrid grid(image);
    const PixelLoop<MarcherT> pixels(params, camera, spp, deepOpacity, image);
    ProgressMeter meter(options.progress, options.progressInterval, RenderProgress::Phase::Tiles,
                        std::uint64_t(grid.count()));
    tbb::task_arena arena = workerArena(options.threads);
    std::vector<std::uint64_t> work;
    if (meter.active()) {
        work = tileWork(makeMarcher, grid, camera, spp, arena);
        std::uint64_t total = 0;
        for (const std::uint64_t w : work) total += w;
        meter.setWorkTotal(total);
    }
    std::atomic<std::uint64_t> samples{0}, shadowSamples{0};
    // Tiles [first, first + count), one marcher per task (thread-local state: an accessor
    // and span buffers, never shared); tile first + k's deep samples into deep[k].
    auto renderRange = [&](int first, int count, std::vector<DeepTile>* deep) {
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, count, 1), [&](const tbb::blocked_range<int>& range) {
                MarcherT marcher = makeMarcher();
                LayerPixel layers(options.layers, image, params.background);
                for (int k = range.begin(); k != range.end(); ++k) {
                    int x0, y0, x1, y1;
                    grid.box(first + k, x0, y0, x1, y1);
                    DeepTile* deepTile = deep ? &(*deep)[std::size_t(k)] : nullptr;
                    for (int j = y0; j < y1; ++j)
                        for (int i = x0; i < x1; ++i) pixels.render(marcher, layers, deepTile, i, j);
                    meter.add(1, work.empty() ? 0 : work[std::size_t(first + k)]);
                }
                const MarchCounters counted = marcher.counters();
                samples += counted.samples;
                shadowSamples += counted.shadowSamples;
            });
        });
    };
    if (!(MarcherT::kDeep && options.deep)) {
        renderRange(0, grid.count(), nullptr);
    } else {
        std::vector<DeepTile> band{std::size_t(grid.tilesX)};
        DeepBand rowsOut;
        for (int by = 0; by < grid.tilesY; ++by) {
            for (DeepTile& t : band) {
                t.counts.clear();
                t.samples.clear();
            }
            renderRange(by * grid.tilesX, grid.tilesX, &band);
            const int rows = std::min(kTileSize, grid.height - by * kTileSize);
            gatherBand(band, grid.x, grid.y + by * kTileSize, grid.width, rows, kTileSize, rowsOut);
            options.deep(rowsOut);
        }
    }
    meter.finish();
    stats.samples = samples;
    stats.shadowSamples = shadowSamples;
    stats.cameraRays = std::uint64_t(grid.width) * grid.height * spp;
}

}  // namespace vdbmarch
