#pragma once
/// @file ReferenceQuadrature.h
/// The tests' own reading of a grid as model.md §1 defines the medium (OpenVDB's reader,
/// NaN/Inf and negatives 0, inactive values and the background 0, active tiles kept) and
/// a fine midpoint quadrature along rays through it with OpenVDB's BoxSampler: the
/// independent reference of the real-file quadrature tests.
#include <openvdb/io/File.h>
#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/Interpolation.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "support/ReferencePhase.h"
#include "vdbmarch/core/openvdb/Grids.h"
#include "vdbmarch/engine/RenderSettings.h"

namespace vdbmarch::test {

using openvdb::Vec3d;

/// The density of model.md §1 as a plain OpenVDB float grid: NaN/Inf and negatives 0,
/// inactive values and the background 0, active tiles kept.
inline openvdb::FloatGrid::Ptr referenceDensity(const std::string& path, const std::string& name, int index) {
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open();
    // OpenVDB's own name for the index-th grid of a repeated name is "name[index]".
    const openvdb::GridBase::Ptr base = file.readGrid(index ? name + "[" + std::to_string(index) + "]" : name);
    file.close();
    if (!base) return nullptr;
    openvdb::FloatGrid::Ptr out;
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(base)) {
        out = f->deepCopy();
    } else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(base)) {
        out = openvdb::FloatGrid::create(0.0f);
        out->setTransform(d->transform().copy());
        auto acc = out->getAccessor();
        for (auto v = d->cbeginValueOn(); v; ++v) {
            if (v.isVoxelValue()) acc.setValue(v.getCoord(), float(*v));
            else out->fill(v.getBoundingBox(), float(*v), true);
        }
    } else {
        return nullptr;
    }
    for (auto v = out->tree().beginValueOff(); v; ++v) v.setValue(0.0f);
    for (auto v = out->tree().beginValueOn(); v; ++v)
        if (!std::isfinite(*v) || *v < 0) v.setValue(0.0f);
    openvdb::tools::changeBackground(out->tree(), 0.0f);
    return out;
}

struct Quadrature {
    const openvdb::FloatGrid& grid;
    openvdb::FloatGrid::ConstAccessor acc = grid.getConstAccessor();
    Vec3d lo, hi;  ///< M in index space
    double voxel = grid.voxelSize()[0];

    explicit Quadrature(const openvdb::FloatGrid& g) : grid(g) {
        const openvdb::CoordBBox b = g.evalActiveVoxelBoundingBox();
        lo = b.min().asVec3d() - Vec3d(1.0);
        hi = b.max().asVec3d() + Vec3d(1.0);
    }
    double d(const Vec3d& i) { return openvdb::tools::BoxSampler::sample(acc, i); }
    /// [s0, s1] of p + s·dir (index space, s in world units) inside M, s ≥ 0.
    bool clip(const Vec3d& p, const Vec3d& dir, double& s0, double& s1) const {
        s0 = 0;
        s1 = 1e300;
        for (int a = 0; a < 3; ++a) {
            if (dir[a] == 0) {
                if (p[a] < lo[a] || p[a] > hi[a]) return false;
                continue;
            }
            const double ta = (lo[a] - p[a]) / dir[a], tb = (hi[a] - p[a]) / dir[a];
            s0 = std::max(s0, std::min(ta, tb));
            s1 = std::min(s1, std::max(ta, tb));
        }
        return s0 < s1;
    }
    /// Midpoint rule of ∫ d over [s0, s1] with about `perVoxel` points a voxel.
    double depth(const Vec3d& p, const Vec3d& dir, double s0, double s1, double perVoxel) {
        const int n = std::max(1, int(std::ceil((s1 - s0) / voxel * perVoxel)));
        const double h = (s1 - s0) / n;
        double sum = 0;
        for (int k = 0; k < n; ++k) sum += d(p + dir * (s0 + (k + 0.5) * h));
        return sum * h;
    }
};

/// A pinhole of the tests' own (model.md §4): 1.4 box diagonals from the box centre `c`
/// along (0.1, 0.2, 1), looking at it, 20×12 pixels across a 40° horizontal field.
struct ReferenceCamera {
    static constexpr int W = 20, H = 12;
    static constexpr double fov = 40;
    Vec3d c, eye, fwd, right, up;
    double tx, ty;

    ReferenceCamera(const Vec3d& centre, double diagonal)
        : c(centre), eye(centre + Vec3d(0.1, 0.2, 1.0).unit() * 1.4 * diagonal), fwd((c - eye).unit()),
          right(fwd.cross(Vec3d(0, 1, 0)).unit()), up(right.cross(fwd)), tx(std::tan(fov * kPiRef / 360)),
          ty(tx * H / W) {}

    /// The unit direction through the centre of pixel (i, j), j = 0 at the top.
    Vec3d ray(int i, int j) const {
        return (fwd + right * ((2 * (i + 0.5) / W - 1) * tx) + up * ((1 - 2 * (j + 0.5) / H) * ty)).unit();
    }
    /// The same camera in the renderer's terms.
    void apply(RenderSettings& s) const {
        s.camera.eye = Vec3(eye.x(), eye.y(), eye.z());
        s.camera.lookat = Vec3(c.x(), c.y(), c.z());
        s.camera.fov = fov;
        s.camera.width = W;
        s.camera.height = H;
    }
};

/// A rendered image against reference radiance L and transmittance T, pixel by pixel.
struct ImageVsReference {
    double num = 0, den = 0, sumA = 0, sumB = 0, alphaA = 0, alphaB = 0;

    void add(const float* px, double L, double T) {
        for (int k = 0; k < 3; ++k) {
            num += (px[k] - L) * (px[k] - L);
            den += L * L;
            sumA += px[k];
            sumB += L;
        }
        alphaA += px[3];
        alphaB += 1 - T;
    }
    double rmse() const { return std::sqrt(num / den); }      ///< relative RMSE of RGB
    double mean() const { return sumA / sumB - 1; }           ///< relative error of the mean
    double alphaMean() const { return alphaA / alphaB - 1; }  ///< relative error of alpha's mean
};

}  // namespace vdbmarch::test
