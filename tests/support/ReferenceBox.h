#pragma once
/// @file ReferenceBox.h
/// Single scattering through a homogeneous box in closed form, written for the tests from
/// model.md §5 alone: the box is axis-aligned in *index* space and placed in the world by
/// any affine map (rotation, shear, non-uniform scale, offset, mirroring), so the same
/// formula checks the product's handling of grid transforms.
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "support/ReferencePhase.h"
#include "vdbmarch/core/Vec3.h"

namespace vdbmarch::test {

struct BoxLight {
    Vec3 dir;  ///< world, unit, toward the light
    Rgb E;
};

/// The world-to-index map of an affine grid transform, index = M · (world − offset),
/// applied to points and (unit world) directions.
struct WorldToIndex {
    double m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    Vec3 offset{0, 0, 0};
    Vec3 point(const Vec3& p) const { return dir(p - offset); }
    Vec3 dir(const Vec3& d) const {
        return Vec3(m[0][0] * d.x + m[0][1] * d.y + m[0][2] * d.z, m[1][0] * d.x + m[1][1] * d.y + m[1][2] * d.z,
                    m[2][0] * d.x + m[2][1] * d.y + m[2][2] * d.z);
    }
};

/// One camera ray (world eye, unit w) through the box [lo, hi]³ of index space holding
/// density rho: L and T in closed form. Distances are world distances: in index space
/// the ray is map.point(eye) + t·map.dir(w). Along the ray, the distance to the box's
/// exit toward a light is the minimum of three linear functions of t; on each piece
/// where one of them is the minimum, the integrand T(0,t)·σs·ρ·p·E·T_l(t) is a single
/// exponential in t.
inline void boxRay(const Vec3& eyeWorld, const Vec3& w, double lo, double hi, double rho, const Rgb& sigmaA,
                   const Rgb& sigmaS, double g, const std::vector<BoxLight>& lights, Rgb& L, Rgb& T,
                   const WorldToIndex& map = {}) {
    L = Rgb(0.0);
    T = Rgb(1.0);
    const Vec3 eye = map.point(eyeWorld), wi = map.dir(w);
    double t0 = 0, t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
        if (wi[a] == 0) {
            if (eye[a] < lo || eye[a] > hi) return;
            continue;
        }
        double ta = (lo - eye[a]) / wi[a], tb = (hi - eye[a]) / wi[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    if (!(t1 > t0)) return;
    for (int c = 0; c < 3; ++c) T[c] = std::exp(-(sigmaA[c] + sigmaS[c]) * rho * (t1 - t0));
    for (const BoxLight& l : lights) {
        const Vec3 li = map.dir(l.dir);
        // Exit distance along l.dir from x(t) through face a: alpha_a + beta_a·t.
        std::vector<std::pair<double, double>> lines;
        for (int a = 0; a < 3; ++a) {
            if (li[a] == 0) continue;
            const double face = li[a] > 0 ? hi : lo;
            lines.push_back({(face - eye[a]) / li[a], -wi[a] / li[a]});
        }
        std::vector<double> cuts = {t0, t1};
        for (std::size_t i = 0; i < lines.size(); ++i)
            for (std::size_t j = i + 1; j < lines.size(); ++j) {
                const double db = lines[i].second - lines[j].second;
                if (db == 0) continue;
                const double t = (lines[j].first - lines[i].first) / db;
                if (t > t0 && t < t1) cuts.push_back(t);
            }
        std::sort(cuts.begin(), cuts.end());
        const double phase = hgReference(g, dot(l.dir, w));
        for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
            const double ta = cuts[k], tb = cuts[k + 1], mid = 0.5 * (ta + tb);
            auto line = *std::min_element(lines.begin(), lines.end(), [&](const auto& x, const auto& y) {
                return x.first + x.second * mid < y.first + y.second * mid;
            });
            for (int c = 0; c < 3; ++c) {
                const double k1 = (sigmaA[c] + sigmaS[c]) * rho;  // extinction per world unit
                if (k1 == 0) continue;
                // ∫ exp(−k1 (t − t0)) exp(−k1 (α + β t)) dt = ∫ exp(−k1 (α − t0) − k1 (1 + β) t) dt
                const double a = k1 * (1 + line.second), base = -k1 * (line.first - t0);
                const double integral = std::abs(a) < 1e-12 ? (tb - ta) * std::exp(base - a * mid)
                                                            : (std::exp(base - a * ta) - std::exp(base - a * tb)) / a;
                L[c] += sigmaS[c] * rho * phase * l.E[c] * integral;
            }
        }
    }
}

}  // namespace vdbmarch::test
