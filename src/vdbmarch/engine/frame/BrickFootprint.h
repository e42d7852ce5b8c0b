#pragma once
/// @file BrickFootprint.h
/// Which bricks of a light cache the camera sees, for `--light-cache auto` (a brick it
/// never reaches saves no exact shadow rays): the camera samples that fall in each. A
/// pre-pass marches every stride-th pixel of the whole frame (not the tile window: every
/// tile of a frame builds the same cache) through the density alone, with the frame's
/// camera step, the steps' transmittance on σt,min and early termination, and counts the
/// samples with d > 0 per brick, each standing for stride² pixels × spp. A brick behind the smoke or outside the
/// view gets none, where the frame-wide estimate (FramePlan.cpp) gave every brick the same
/// footprint. Integer counts summed, so the same for any thread count. The pre-pass's
/// rays lie `stride` pixels apart, so a brick that projects to fewer pixels (far, or a
/// shell seen edge-on) can fall between them while the camera's own rays reach it:
/// seenBricks() counts every neighbour of a brick the pre-pass saw as seen too.
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/core/ExpNeg.h"
#include "vdbmarch/engine/MarchParams.h"
#include "vdbmarch/engine/field/Trilinear.h"
#include "vdbmarch/engine/film/Camera.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"
#include "vdbmarch/engine/majorant/StepLoop.h"

namespace vdbmarch {

/// Pre-pass rays at most (the stride grows with the frame past it): about 1/16 of a
/// 1920×1080 frame's pixels.
inline constexpr double kFootprintRays = 250000;

/// @brief The pixel stride of the pre-pass over a width × height frame: 4, or more to
/// stay near kFootprintRays.
inline int footprintStride(int width, int height) {
    return std::max(4, int(std::ceil(std::sqrt(double(width) * height / kFootprintRays))));
}

/// @brief Expected camera samples with d > 0 in each of `bricks` (sorted), in the calling
/// task arena.
template <class FieldT>
std::vector<double> cameraSamplesPerBrick(const FieldT& field, const MarchParams& p, const Camera& camera, int spp,
                                          const std::vector<BrickOrigin>& bricks) {
    const int stride = footprintStride(camera.width(), camera.height());
    const int columns = (camera.width() + stride - 1) / stride, rows = (camera.height() + stride - 1) / stride;
    const MediumGeometry& g = p.geometry;
    tbb::combinable<std::vector<std::uint64_t>> counts([&] { return std::vector<std::uint64_t>(bricks.size(), 0); });
    tbb::parallel_for(tbb::blocked_range<int>(0, rows), [&](const tbb::blocked_range<int>& r) {
        std::vector<std::uint64_t>& mine = counts.local();
        auto sampler = field.sampler();
        SpanList spans;
        for (int row = r.begin(); row != r.end(); ++row)
            for (int column = 0; column < columns; ++column) {
                // The centre of the pixel block this ray stands for.
                const double px = std::min(camera.width() - 0.5, (column + 0.5) * stride);
                const double py = std::min(camera.height() - 0.5, (row + 0.5) * stride);
                const Vec3 dir = camera.direction(px, py);
                const Ray ray{g.worldToIndex.apply(camera.eye()), g.worldToIndex.applyLinear(dir)};
                double t0 = 0, t1 = std::numeric_limits<double>::infinity();
                if (!clipToBox(ray, g.boxLo, g.boxHi, t0, t1)) continue;
                field.spans(ray, t0, t1, spans);
                double T = 1;
                BrickOrigin last{{1, 1, 1}};  // not a brick origin: none yet
                std::size_t index = bricks.size();
                forEachStep(spans, t0, t1, p.h, 0.5, [&](double t, std::int64_t) {
                    const Vec3 x = ray.at(t);
                    const double d = sampler.density(x) * p.medium.densityScale;
                    if (!(d > 0)) return true;
                    const BrickOrigin b = brickOf(floorInt(x.x), floorInt(x.y), floorInt(x.z));
                    if (!sameBrick(b, last)) {  // about 2·8/h samples share a brick
                        last = b;
                        const auto it = std::lower_bound(bricks.begin(), bricks.end(), b);
                        index = it != bricks.end() && *it == b ? std::size_t(it - bricks.begin()) : bricks.size();
                    }
                    if (index < bricks.size()) ++mine[index];
                    T *= expNeg(p.medium.sigmaTMin * d * p.h);
                    return !(T < p.minT);
                });
            }
    });
    std::vector<double> out(bricks.size(), 0.0);
    const double weight = double(stride) * stride * spp;
    counts.combine_each([&](const std::vector<std::uint64_t>& c) {
        for (std::size_t i = 0; i < c.size(); ++i) out[i] += double(c[i]);
    });
    for (double& e : out) e *= weight;
    return out;
}

/// @brief Which of `bricks` (sorted) the camera sees: those with samples in `perBrick`
/// (cameraSamplesPerBrick()) and their 26 neighbours. (On the 995³ fog sphere at
/// 960×540 the pre-pass's bricks alone left the shell bricks between its rays to exact
/// shadow rays: 5.25 G shadow cells and a 172 s render, against 0.35 G and 15 s with
/// every pixel in the pre-pass.)
inline std::vector<std::uint8_t> seenBricks(const std::vector<BrickOrigin>& bricks,
                                            const std::vector<double>& perBrick) {
    std::vector<std::uint8_t> seen(bricks.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, bricks.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b != r.end(); ++b) {
            bool any = perBrick[b] > 0;
            for (int n = 0; n < 27 && !any; ++n) {
                if (n == 13) continue;  // the brick itself
                const BrickOrigin o{{bricks[b][0] + (n / 9 - 1) * kBrickSize, bricks[b][1] + (n / 3 % 3 - 1) * kBrickSize,
                                     bricks[b][2] + (n % 3 - 1) * kBrickSize}};
                const auto it = std::lower_bound(bricks.begin(), bricks.end(), o);
                any = it != bricks.end() && *it == o && perBrick[std::size_t(it - bricks.begin())] > 0;
            }
            seen[b] = any;
        }
    });
    return seen;
}

}  // namespace vdbmarch
