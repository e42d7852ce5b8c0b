#pragma once
/// @file BatchedSteps.h
/// RayMarcher's steps in a beauty frame without grid terms (most frames), kLanes lattice
/// points at a time, with the bits of step() one point at a time. What does not depend on
/// the order of the steps is done over the whole batch, the arithmetic in SIMD lanes
/// (core/Lanes.h: each lane the scalar operations); what does — T and L — runs in ray order:
///   1. positions and densities: a uniform brick's value, else the cell's corners, blended
///      in lanes;
///   2. each step's e^−τ and 1 − e^−τ, in lanes;
///   3. T through the batch in ray order, which fixes the step after which the ray stops
///      (T < min_T, model.md §6) before any light is asked for;
///   4. up to that step, each light's optical depth one point at a time (the light cache,
///      or a shadow ray where it holds nothing) and its transmittance in lanes;
///   5. L in ray order: L += T·albedo·(1 − e^−τ)·in, the sum step() forms.
/// Points past the stop had their density read (1–2) and nothing else.
#include <algorithm>

#include "vdbmarch/engine/integrator/RayMarcher.h"

namespace vdbmarch {

template <class FieldT, ShadowEstimator Estimator, bool Cached, class Kind>
void RayMarcher<FieldT, Estimator, Cached, Kind>::batchDensities(const Ray& ray, int n) {
    Batch& b = mBatch;
    const bool nearest = mParams.geometry.interpolation == Interpolation::Nearest;
    bool anyCell = false;
    for (int i = 0; i < n; ++i) {
        const Vec3 x = ray.at(b.t[i]);
        b.x[i] = x;
        b.cell[i] = false;
        // ⌊x⌋ once for the uniform table, the corners and the light cache.
        std::array<int, 3>& c0 = b.floorX[i];
        c0 = {floorInt(x.x), floorInt(x.y), floorInt(x.z)};
        if (inUniformBrick(c0[0], c0[1], c0[2])) {
            b.raw[i] = mUniformValue;
        } else if (nearest) {
            b.raw[i] = mSampler.density(x);
        } else {
            // densityAt()'s cell and fractions; its trilinear() runs in the lanes below.
            const int bx = c0[0], by = c0[1], bz = c0[2];
            float v[8];
            mSampler.corners(bx, by, bz, v);
            for (int c = 0; c < 8; ++c) b.corners.v[c][i] = v[c];
            b.corners.f[0][i] = x.x - bx;
            b.corners.f[1][i] = x.y - by;
            b.corners.f[2][i] = x.z - bz;
            b.cell[i] = true;
            anyCell = true;
        }
    }
    if (!anyCell) return;
    alignas(64) double blended[lanes::kLanes];
    mLanes.trilinear(b.corners, blended);
    for (int i = 0; i < n; ++i)
        if (b.cell[i]) b.raw[i] = blended[i];
}

template <class FieldT, ShadowEstimator Estimator, bool Cached, class Kind>
void RayMarcher<FieldT, Estimator, Cached, Kind>::batchLights(int end, const SampleKey& key) {
    constexpr int C = Extinction::kChannels;
    const MarchParams& p = mParams;
    Batch& b = mBatch;
    const std::size_t lights = p.lights.size();
    for (std::size_t d = 0; d < p.lights.directional.size(); ++d) {
        const DirectionalLight& l = p.lights.directional[d];
        // inscatter()'s depth: the cache's where it holds one (its blend in lanes), else a
        // shadow ray.
        double depth[lanes::kLanes] = {};
        bool anyCell = false;
        for (int i = 0; i < end; ++i) {
            b.cell[i] = false;
            if (!b.active[i]) continue;
            if constexpr (Cached) {
                float v[8];
                double f[3];
                const auto source = mCache->lookup(
                    d, b.x[i], b.floorX[i], mCacheCursor,
                    [&](const Vec3& y, std::size_t li, Vec3& exit) {
                        return mShadow.nearField(y, p.lights.directional[li], exit);
                    },
                    v, f, depth[i]);
                if (source == SparseLightCache::Source::Value) continue;
                if (source == SparseLightCache::Source::Cell) {
                    for (int c = 0; c < 8; ++c) b.corners.v[c][i] = v[c];
                    for (int a = 0; a < 3; ++a) b.corners.f[a][i] = f[a];
                    b.cell[i] = anyCell = true;
                    continue;
                }
            }
            double ul = 0.0;
            if constexpr (Estimator == ShadowEstimator::Lattice)
                ul = hashUniform(p.seed, key.pixel, key.sample, shadowStream(b.k[i], int(l.index)));
            depth[i] = mShadow.depth(b.x[i], l, ul);
        }
        if (anyCell) {
            alignas(64) double blended[lanes::kLanes];
            mLanes.trilinear(b.corners, blended);
            for (int i = 0; i < end; ++i)
                if (b.cell[i]) depth[i] = blended[i];
        }
        for (int c = 0; c < C; ++c) {
            for (int i = 0; i < lanes::kLanes; ++i) b.depth[c][i] = mMedium.sigmaT[c] * depth[i];
            mLanes.expNeg(b.depth[c], b.lightT[c]);
        }
        for (int i = 0; i < end; ++i) {
            if (!b.active[i]) continue;
            const Rgb lightT = C == 1 ? Rgb(b.lightT[0][i]) : Rgb(b.lightT[0][i], b.lightT[1][i], b.lightT[2][i]);
            mBatchLightIn[std::size_t(i) * lights + l.index] = mPhaseE[l.index] * lightT;
        }
    }
    for (const PointLight& l : p.lights.point)
        for (int i = 0; i < end; ++i)
            if (b.active[i]) mBatchLightIn[std::size_t(i) * lights + l.index] = pointLight(b.x[i], l, key, b.k[i]);
}

template <class FieldT, ShadowEstimator Estimator, bool Cached, class Kind>
bool RayMarcher<FieldT, Estimator, Cached, Kind>::stepBatch(const Ray& ray, int n, const SampleKey& key, double Lio[3],
                                                            double Tio[3]) {
    constexpr int C = Extinction::kChannels;
    // Local copies: the sums below then stay in registers instead of going through memory.
    double L[3] = {Lio[0], Lio[1], Lio[2]}, T[3] = {Tio[0], Tio[1], Tio[2]};
    const MarchParams& p = mParams;
    Batch& b = mBatch;
    batchDensities(ray, n);
    // Extinction::step()'s τ = (σt·d)·h per channel; 0 where the step is skipped.
    for (int i = 0; i < n; ++i) {
        const double d = b.raw[i] * mMedium.densityScale;
        b.active[i] = d > 0;
        for (int c = 0; c < C; ++c) b.tau[c][i] = b.active[i] ? mMedium.sigmaT[c] * d * p.h : 0.0;
    }
    for (int c = 0; c < C; ++c) mLanes.keptAbsorbed(b.tau[c], b.kept[c], b.absorbed[c]);

    int end = n;
    bool go = true;
    for (int i = 0; i < n && go; ++i) {
        if (!b.active[i]) continue;
        for (int c = 0; c < 3; ++c) {
            b.Tb[i][c] = T[c];
            T[c] *= b.kept[C == 1 ? 0 : c][i];
        }
        if (std::max(T[0], std::max(T[1], T[2])) < p.minT) end = i + 1, go = false;
    }
    mSamples += std::uint64_t(end);

    batchLights(end, key);
    const std::size_t lights = p.lights.size();
    const Rgb& albedo = mMedium.albedo;
    for (int i = 0; i < end; ++i) {
        if (!b.active[i]) continue;
        Rgb in(0.0);
        for (std::size_t l = 0; l < lights; ++l) in += mBatchLightIn[std::size_t(i) * lights + l];
        for (int c = 0; c < 3; ++c) L[c] += b.Tb[i][c] * albedo[c] * b.absorbed[C == 1 ? 0 : c][i] * in[c];
    }
    for (int c = 0; c < 3; ++c) Lio[c] = L[c], Tio[c] = T[c];
    return go;
}

}  // namespace vdbmarch
