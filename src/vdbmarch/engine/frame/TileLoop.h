#pragma once
/// @file TileLoop.h
/// The parallel loop over a window's 16² tiles: one ray marcher per task, the stratified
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

/// @brief Renders image's window of the frame with the marchers `makeMarcher()` returns,
/// one per task (a RayMarcher, whose sink says whether it keeps layers and deep
/// segments); a pixel's samples depend on its place in the frame only, never on the
/// tile, task or thread. `deepOpacity` > 0 with deep output.
template <class MakeMarcher>
void renderTiles(MakeMarcher&& makeMarcher, const MarchParams& params, double deepOpacity, const Camera& camera,
                 int spp, const RenderOptions& options, Image& image, RenderStats& stats) {
    using MarcherT = decltype(makeMarcher());
    constexpr bool kLayers = MarcherT::kLayers, kDeep = MarcherT::kDeep;
    constexpr int kTile = kTileSize;
    const int w = camera.width();
    const int wx = image.x, wy = image.y, ww = image.width, wh = image.height;
    const int tilesX = (ww + kTile - 1) / kTile, tilesY = (wh + kTile - 1) / kTile;
    int rows, cols;
    strata(spp, rows, cols);
    const bool opaque = maxComponent(params.background) > 0;
    std::atomic<std::uint64_t> samples{0}, shadowSamples{0};
    // The beauty's channels, found by name once per frame (the film may hold more).
    int channel[4];
    for (int c = 0; c < 4; ++c) channel[c] = image.channelIndex(Image::beauty()[std::size_t(c)]);
    ProgressMeter meter(options.progress, options.progressInterval, RenderProgress::Phase::Tiles,
                        std::uint64_t(tilesX) * tilesY);
    tbb::task_arena arena = workerArena(options.threads);
    // With a progress display, each tile weighs what five of its rays (its corners and
    // centre) cost a probe marcher, in samples and shadow samples, plus one per ray: the
    // first tiles of a cloud are often empty sky, so counting tiles alike would promise an
    // ETA far too short. The probe's own marcher and counters: no pixel depends on it.
    std::vector<std::uint64_t> work;
    if (meter.active()) {
        work.resize(std::size_t(tilesX) * tilesY);
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 64), [&](const tbb::blocked_range<int>& r) {
                MarcherT probe = makeMarcher();
                for (int tile = r.begin(); tile != r.end(); ++tile) {
                    const int x0 = wx + (tile % tilesX) * kTile, y0 = wy + (tile / tilesX) * kTile;
                    const int x1 = std::min(x0 + kTile, wx + ww), y1 = std::min(y0 + kTile, wy + wh);
                    const double xs[5] = {double(x0), double(x1), double(x0), double(x1), 0.5 * (x0 + x1)};
                    const double ys[5] = {double(y0), double(y0), double(y1), double(y1), 0.5 * (y0 + y1)};
                    const MarchCounters before = probe.counters();
                    for (int k = 0; k < 5; ++k)
                        probe.radiance(camera.eye(), camera.direction(xs[k], ys[k]),
                                       SampleKey{std::uint64_t(y0) * w + std::uint64_t(x0), std::uint32_t(k)});
                    const MarchCounters after = probe.counters();
                    const double perRay =
                        double(after.samples - before.samples + after.shadowSamples - before.shadowSamples) / 5;
                    work[std::size_t(tile)] = std::uint64_t(double(x1 - x0) * double(y1 - y0) * spp * (1 + perRay));
                }
            });
        });
        std::uint64_t total = 0;
        for (const std::uint64_t tileWork : work) total += tileWork;
        meter.setWorkTotal(total);
    }

    // A tile's deep samples (model.md §9), per pixel in the tile's row-major order.
    struct DeepTile {
        DeepPixel merger;
        std::vector<std::uint32_t> counts;
        std::vector<DeepSample> samples;
    };
    const bool deep = kDeep && options.deep;
    const RayLayers noTerms;
    auto renderTile = [&](MarcherT& marcher, LayerPixel& layers, DeepTile* deepTile, int tile) {
        const int x0 = wx + (tile % tilesX) * kTile, y0 = wy + (tile / tilesX) * kTile;
        for (int j = y0; j < std::min(y0 + kTile, wy + wh); ++j)
            for (int i = x0; i < std::min(x0 + kTile, wx + ww); ++i) {
                double sum[4] = {0, 0, 0, 0}, behind[3] = {0, 0, 0};
                const std::uint64_t pixel = std::uint64_t(j) * w + i;
                if (layers.active()) layers.begin();
                if (deepTile) deepTile->merger.begin(deepOpacity);
                for (int s = 0; s < spp; ++s) {
                    const double px = i + ((s % cols) + 0.5) / cols, py = j + ((s / cols) + 0.5) / rows;
                    const Radiance r = marcher.radiance(camera.eye(), camera.direction(px, py),
                                                        SampleKey{pixel, std::uint32_t(s)});
                    for (int c = 0; c < 3; ++c) sum[c] += r.L[c] + r.T[c] * params.background[c];
                    sum[3] += opaque ? 1.0 : 1.0 - (r.T[0] + r.T[1] + r.T[2]) / 3.0;
                    if (layers.active()) {
                        // Layers of T alone (transmittance, background) need no split terms.
                        if constexpr (kLayers) layers.add(marcher.sink().layers(), r.T);
                        else layers.add(noTerms, r.T);
                    }
                    if constexpr (kDeep) {
                        if (deepTile) {
                            deepTile->merger.addStratum(marcher.sink().segments());
                            for (int c = 0; c < 3; ++c) behind[c] += r.T[c] * params.background[c];
                        }
                    }
                }
                float* out = image.pixel(i - wx, j - wy);
                for (int c = 0; c < 4; ++c) out[channel[c]] = static_cast<float>(sum[c] / spp);
                if (layers.active()) layers.write(out, spp);
                if (deepTile)
                    deepTile->counts.push_back(deepTile->merger.finish(
                        Rgb(behind[0] / spp, behind[1] / spp, behind[2] / spp), deepTile->samples));
            }
        meter.add(1, work.empty() ? 0 : work[std::size_t(tile)]);
    };
    auto countSamples = [&](const MarcherT& marcher) {
        const MarchCounters counted = marcher.counters();
        samples += counted.samples;
        shadowSamples += counted.shadowSamples;
    };
    if (!deep) {
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1), [&](const tbb::blocked_range<int>& range) {
                // Thread-local state per task: an accessor and span buffers, never shared.
                MarcherT marcher = makeMarcher();
                LayerPixel layers(options.layers, image, params.background);
                for (int tile = range.begin(); tile != range.end(); ++tile) renderTile(marcher, layers, nullptr, tile);
                countSamples(marcher);
            });
        });
    } else {
        // Deep output streams: a band of tiles at a time, handed over in row order, so that
        // only one band's samples are ever held (the budget counts one: RenderLimits).
        std::vector<DeepTile> band{std::size_t(tilesX)};
        DeepBand rowsOut;
        for (int by = 0; by < tilesY; ++by) {
            for (DeepTile& t : band) {
                t.counts.clear();
                t.samples.clear();
            }
            arena.execute([&] {
                tbb::parallel_for(tbb::blocked_range<int>(0, tilesX, 1), [&](const tbb::blocked_range<int>& range) {
                    MarcherT marcher = makeMarcher();
                    LayerPixel layers(options.layers, image, params.background);
                    for (int tx = range.begin(); tx != range.end(); ++tx)
                        renderTile(marcher, layers, &band[std::size_t(tx)], by * tilesX + tx);
                    countSamples(marcher);
                });
            });
            gatherBand(band, wx, wy + by * kTile, ww, std::min(kTile, wh - by * kTile), kTile, rowsOut);
            options.deep(rowsOut);
        }
    }
    meter.finish();
    stats.samples = samples;
    stats.shadowSamples = shadowSamples;
    stats.cameraRays = std::uint64_t(ww) * wh * spp;
}

}  // namespace vdbmarch
