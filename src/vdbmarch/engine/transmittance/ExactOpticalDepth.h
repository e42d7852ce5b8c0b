#pragma once
/// @file ExactOpticalDepth.h
/// The `exact` shadow estimator of model.md §6: ∫ d along a ray, cell by cell. Inside a
/// lattice cell the trilinear interpolant along a line is a cubic in t, so the 2-point
/// Gauss–Legendre rule integrates each chord exactly (to rounding); with nearest
/// interpolation a voxel cell holds a constant, so chord × value is exact.
///
/// Why this gives the same bits under any traversal: a cell's chord comes from its own
/// index planes and the ray's fixed clip [s0, s1], never from where a span or a walk
/// began; cells are summed in ray order; a cell with a non-zero corner lies inside every
/// traversal's spans (they cover every non-zero voxel dilated by a voxel), and an all-zero
/// cell adds nothing. So every traversal sums the same non-zero terms in the same order.
///
/// A uniform brick (UniformBrick.h) is one term: its constant times the chord from the
/// first cell of it the walk enters to the brick's exit plane — the plane the cell walk
/// would have left it by, the same expression — after which the walk goes on from the
/// cell beyond. Whether a brick is uniform is the same for every sampler of a medium, so
/// the terms are still the same for every traversal. A brick whose term would cross the
/// early stop is walked cell by cell, so a ray stops where it always did. Consecutive
/// uniform bricks (a fog's interior) are crossed brick to brick without the cell walk in
/// between: the same exit planes, the same next brick and the same terms as one brick at
/// a time, so the same bits, at a fraction of the work (the 995³ fog sphere's cache
/// build: 39.0 → 23.6 s at 960×540, with BrickMap's whole-block spans).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "vdbmarch/core/Brick.h"
#include "vdbmarch/engine/field/Trilinear.h"
#include "vdbmarch/engine/majorant/Ray.h"
#include "vdbmarch/engine/majorant/Span.h"

namespace vdbmarch {

/// @brief Whether a cell's eight corners hold one value.
inline bool uniform(const float v[8]) {
    return v[1] == v[0] && v[2] == v[0] && v[3] == v[0] && v[4] == v[0] && v[5] == v[0] && v[6] == v[0] &&
           v[7] == v[0];
}

/// @brief ∫ of the trilinear interpolant of cell `c`'s corners `v` along o + t·d over
/// [ta, tb] by the 2-point Gauss–Legendre rule: exact (to rounding) for the cubic it is
/// along a line. Nodes are clamped onto the cell against rounding at its faces.
///
/// The two nodes run in the two lanes of one SSE2 register (x86-64's baseline, so every
/// x86-64 CPU runs this code): each lane does the scalar rule's operations in its order
/// (IEEE double add, multiply, min and max: the same bits; min/max differ from std::min/max
/// only on a signed zero, which adds to a corner value alike), the sum node 1 + node 2.
[[gnu::always_inline]] inline double gaussChord(const float v[8], const int c[3], const Vec3& o, const Vec3& d, double ta, double tb) {
    constexpr double kGauss = 0.57735026918962576451;  // 1/√3: the 2-point Gauss–Legendre nodes
    const double mid = 0.5 * (ta + tb), half = 0.5 * (tb - ta);
#if defined(__SSE2__)
    const __m128d t = _mm_set_pd(mid + half * kGauss, mid - half * kGauss);  // lane 0: the first node
    const __m128d zero = _mm_setzero_pd(), one = _mm_set1_pd(1.0);
    auto frac = [&](int a) {
        const __m128d p = _mm_add_pd(_mm_set1_pd(o[a]), _mm_mul_pd(_mm_set1_pd(d[a]), t));
        return _mm_min_pd(_mm_max_pd(_mm_sub_pd(p, _mm_set1_pd(double(c[a]))), zero), one);
    };
    const __m128d fx = frac(0), fy = frac(1), fz = frac(2);
    auto corner = [&](int n) { return _mm_set1_pd(double(v[n])); };
    auto lerp = [](__m128d a, __m128d b, __m128d f) { return _mm_add_pd(a, _mm_mul_pd(_mm_sub_pd(b, a), f)); };
    const __m128d z00 = lerp(corner(0), corner(1), fz), z01 = lerp(corner(2), corner(3), fz);
    const __m128d z10 = lerp(corner(4), corner(5), fz), z11 = lerp(corner(6), corner(7), fz);
    const __m128d r = lerp(lerp(z00, z01, fy), lerp(z10, z11, fy), fx);
    return half * _mm_cvtsd_f64(_mm_add_sd(r, _mm_unpackhi_pd(r, r)));
#else
    double sum = 0;
    for (const double t : {mid - half * kGauss, mid + half * kGauss}) {
        const Vec3 p = o + d * t;
        auto frac = [&](int a) { return std::min(1.0, std::max(0.0, p[a] - c[a])); };
        sum += trilinear(v, frac(0), frac(1), frac(2));
    }
    return half * sum;
#endif
}

struct ExactDepthQuery {
    double s0 = 0, s1 = 0;  ///< the ray's clip to M (the same for every traversal)
    double pad = 0;         ///< span ends widened by this, to absorb their rounding
    double scale = 1;       ///< density_scale
    double stop = std::numeric_limits<double>::infinity();  ///< return once the depth exceeds this
    bool nearest = false;
};

/// @brief ∫ scale·d(ray(t)) dt over [s0, s1] ∩ (⋃ spans), cells walked with Amanatides–Woo;
/// `cells` counts the cells whose corners were read and the uniform bricks crossed whole.
/// `SamplerT` provides corners(i, j, k, float[8]), voxel(i, j, k) and uniformDensity(i, j, k).
template <class SamplerT>
double exactOpticalDepth(SamplerT& sampler, const Ray& ray, const SpanList& spans, const ExactDepthQuery& q,
                         std::uint64_t& cells) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    // Cell c covers [c + off, c + 1 + off] on each axis: lattice cells (trilinear) or the
    // voxels' own cells (nearest).
    const double off = q.nearest ? -0.5 : 0.0;
    double inv[3];
    int step[3];
    for (int a = 0; a < 3; ++a) {
        step[a] = ray.d[a] > 0 ? 1 : (ray.d[a] < 0 ? -1 : 0);
        inv[a] = step[a] != 0 ? 1.0 / ray.d[a] : 0.0;
    }
    double depth = 0;
    double done = -kInf;  // exit time of the last cell integrated: walks only move forward
    BrickOrigin asked{{1, 1, 1}};  // the last brick whose uniformity was asked (none yet)
    for (const Span& span : spans) {
        const double ta = std::max(q.s0, span.t0 - q.pad), tb = std::min(q.s1, span.t1 + q.pad);
        if (!(ta <= tb) || tb <= done) continue;
        const Vec3 start = ray.at(std::max(ta, done));
        int cell[3];
        // Each axis's entry and exit plane times of the current cell, from its index; a
        // step along an axis makes the old exit the new entry (the same expression, so the
        // same bits) and computes only the new exit.
        double enter[3] = {-kInf, -kInf, -kInf}, exit[3] = {kInf, kInf, kInf};
        auto plane = [&](int a, int c) { return (c + off - ray.o[a]) * inv[a]; };
        for (int a = 0; a < 3; ++a) {
            cell[a] = floorInt(start[a] - off);
            if (step[a] == 0) continue;
            enter[a] = plane(a, step[a] > 0 ? cell[a] : cell[a] + 1);
            exit[a] = plane(a, step[a] > 0 ? cell[a] + 1 : cell[a]);
        }
        for (;;) {
            const double tEnter = std::max(q.s0, std::max(enter[0], std::max(enter[1], enter[2])));
            const int axis = exit[0] < exit[1] ? (exit[0] < exit[2] ? 0 : 2) : (exit[1] < exit[2] ? 1 : 2);
            const double tExit = std::min(q.s1, exit[axis]);
            if (tExit > done) {
                if (tExit > tEnter && !q.nearest) {
                    BrickOrigin b = brickOf(cell[0], cell[1], cell[2]);
                    if (!sameBrick(b, asked)) {
                        asked = b;
                        float c = sampler.uniformDensity(cell[0], cell[1], cell[2]);
                        double t = tEnter;  // where the brick's term begins
                        bool crossed = false, left = false;
                        // A run of uniform bricks, one term each. Brick to brick, the walk is
                        // the cell walk's own at brick scale: a brick's exit is the exit plane
                        // of its last cell on each axis, the next brick is the one beyond
                        // every plane at that time (ties step too), and its term begins there.
                        while (c > 0.0f) {
                            double out[3];
                            for (int a = 0; a < 3; ++a)
                                out[a] = step[a] == 0 ? kInf : plane(a, step[a] > 0 ? b[a] + kBrickSize : b[a]);
                            const int ax = out[0] < out[1] ? (out[0] < out[2] ? 0 : 2) : (out[1] < out[2] ? 1 : 2);
                            const double tOut = std::min(q.s1, out[ax]);
                            const double part = (tOut - std::max(q.s0, t)) * double(c) * q.scale;
                            if (depth + part > q.stop) break;  // this brick cell by cell
                            ++cells;
                            depth += part;
                            done = t = tOut;
                            crossed = true;
                            if (tOut >= tb) {
                                left = true;
                                break;
                            }
                            for (int a = 0; a < 3; ++a)
                                if (step[a] != 0 && out[a] <= tOut) {
                                    b[a] += step[a] * kBrickSize;
                                    cell[a] = step[a] > 0 ? b[a] : b[a] + kBrickSize - 1;  // its first cell
                                }
                            asked = b;
                            c = sampler.uniformDensity(b[0], b[1], b[2]);
                        }
                        if (left) break;
                        if (crossed) {
                            // The cell of brick `asked` the walk goes on from: on each axis the
                            // first whose exit plane lies past t (from a cell not past it).
                            for (int a = 0; a < 3; ++a) {
                                if (step[a] == 0) continue;
                                while (plane(a, step[a] > 0 ? cell[a] + 1 : cell[a]) <= t) cell[a] += step[a];
                                enter[a] = plane(a, step[a] > 0 ? cell[a] : cell[a] + 1);
                                exit[a] = plane(a, step[a] > 0 ? cell[a] + 1 : cell[a]);
                            }
                            continue;
                        }
                    }
                }
                if (tExit > tEnter) {
                    ++cells;
                    double part;
                    if (q.nearest) {
                        part = (tExit - tEnter) * sampler.voxel(cell[0], cell[1], cell[2]);
                    } else {
                        float v[8];
                        sampler.corners(cell[0], cell[1], cell[2], v);
                        // Corners are finite and ≥ 0 (DensityField.h), so on their bits: none
                        // set is an empty cell, and, where v[0] > 0, all equal to v[0]'s is a
                        // constant one (float == is bit equality for such values): tests
                        // independent of each other, where a float sum or == chain waited
                        // on each corner (-0.0 corners reach the rule, whose part is not > 0).
                        std::uint32_t bits[8];
                        std::memcpy(bits, v, sizeof bits);
                        std::uint32_t any = 0, differ = 0;
                        for (int c = 0; c < 8; ++c) {
                            any |= bits[c];
                            differ |= bits[c] ^ bits[0];
                        }
                        if (any == 0) {
                            part = 0;
                        } else if (differ == 0 && v[0] > 0.0f) {
                            // Inside tiles and other constant regions: the rule gives exactly
                            // half·(c + c) there (trilinear of equal corners is c), so this is
                            // the same bits without its two evaluations.
                            part = 0.5 * (tExit - tEnter) * (double(v[0]) + double(v[0]));
                        } else {
                            part = gaussChord(v, cell, ray.o, ray.d, tEnter, tExit);
                        }
                    }
                    if (part > 0) {
                        depth += part * q.scale;
                        if (depth > q.stop) return depth;
                    }
                }
                done = tExit;
            }
            if (tExit >= tb || step[axis] == 0) break;
            cell[axis] += step[axis];
            enter[axis] = exit[axis];
            exit[axis] = plane(axis, step[axis] > 0 ? cell[axis] + 1 : cell[axis]);
        }
    }
    return depth;
}

}  // namespace vdbmarch
