// Absolute radiometry against closed forms written here, independent of the product's
// code (camera rays, Henyey–Greenstein and the box integral are all re-derived): every
// factor of model.md §5 — irradiance, several lights, chromatic σ, density_scale,
// background and alpha, early termination — would be caught if it were lost.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "support/ReferenceBox.h"
#include "support/ReferencePhase.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "support/LoadedFields.h"

namespace vdbmarch {
namespace {

constexpr double kVoxel = 0.1;
constexpr int kLo = 0, kHi = 15;  // voxels [0, 15]³: with nearest, a box [-0.05, 1.55]³

using test::hgReference;
using test::kPiRef;

/// Voxels of value `value` on [kLo, kHi]³; with --interpolation nearest the density is
/// exactly `value` inside the box [kLo − ½, kHi + ½]·v and 0 outside.
const SparseField& box(float value) {
    static std::map<float, LoadedVolume> cache;
    auto it = cache.find(value);
    if (it == cache.end()) {
        auto grid = test::makeBox({kLo, kLo, kLo}, {kHi, kHi, kHi}, value);
        grid->setTransform(openvdb::math::Transform::createLinearTransform(kVoxel));
        it = cache.emplace(value, test::loadThroughFile(grid, "radiometry-box-" + std::to_string(value) + ".vdb",
                                                        Interpolation::Nearest))
                 .first;
    }
    return test::sparseOf(it->second);
}

using Light = test::BoxLight;
using test::boxRay;

struct Case {
    const char* name = "";
    float voxelValue = 1.0f;
    double densityScale = 1;
    Rgb sigmaA{0.0}, sigmaS{1.2};
    double g = 0;
    std::vector<Light> lights;
    Rgb background{0.0};
};

/// The closed-form image at the pinhole camera of model.md §4 (re-derived: right =
/// forward × up, fov horizontal across the outer pixel edges, j = 0 at the top).
Image referenceImage(const Case& c, const Vec3& eye, const Vec3& lookat, double fovDeg, int W, int H, int spp) {
    const Vec3 fwd = normalize(lookat - eye), right = normalize(cross(fwd, Vec3(0, 1, 0))), up = cross(right, fwd);
    const double tx = std::tan(fovDeg * kPiRef / 360), ty = tx * H / W;
    const double lo = (kLo - 0.5) * kVoxel, hi = (kHi + 0.5) * kVoxel;
    int rows = 1;
    for (int a = 1; a * a <= spp; ++a)
        if (spp % a == 0) rows = a;
    const int cols = spp / rows;
    Image img(W, H);
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            double sum[4] = {0, 0, 0, 0};
            for (int s = 0; s < spp; ++s) {
                const double px = i + ((s % cols) + 0.5) / cols, py = j + ((s / cols) + 0.5) / rows;
                const double sx = (2 * px / W - 1) * tx, sy = (1 - 2 * py / H) * ty;
                const Vec3 w = normalize(fwd + right * sx + up * sy);
                Rgb L, T;
                boxRay(eye, w, lo, hi, c.voxelValue * c.densityScale, c.sigmaA, c.sigmaS, c.g, c.lights, L, T);
                for (int k = 0; k < 3; ++k) sum[k] += L[k] + T[k] * c.background[k];
                sum[3] += maxComponent(c.background) > 0 ? 1.0 : 1.0 - (T[0] + T[1] + T[2]) / 3;
            }
            for (int k = 0; k < 4; ++k) img.pixel(i, j)[k] = float(sum[k] / spp);
        }
    return img;
}

struct Comparison {
    double meanRatio[4];  // product mean / reference mean, per channel (R, G, B, A)
    double relRmse;       // over RGB
};

Comparison compare(const Case& c, double step = 0.2, double minT = 0) {
    const Vec3 eye(0.75, 1.1, 4.0), lookat(0.75, 0.75, 0.75);
    const int W = 48, H = 36, spp = 4;
    RenderSettings s;
    s.camera.eye = eye;
    s.camera.lookat = lookat;
    s.camera.fov = 30;
    s.camera.width = W;
    s.camera.height = H;
    s.medium.sigma_a = c.sigmaA;
    s.medium.sigma_s = c.sigmaS;
    s.medium.g = c.g;
    s.medium.density_scale = c.densityScale;
    s.lights.clear();
    for (const Light& l : c.lights) s.lights.push_back(DirectionalLightSpec{l.dir, l.E});
    s.background = c.background;
    s.render.step = step;
    s.render.spp = spp;
    s.render.interpolation = Interpolation::Nearest;
    s.render.min_transmittance = minT;
    RenderOptions o;
    o.threads = 2;
    const Image img = renderImage(s, box(c.voxelValue), o).image;
    const Image ref = referenceImage(c, eye, lookat, 30, W, H, spp);
    Comparison out{};
    for (int k = 0; k < 4; ++k) {
        double a = 0, b = 0;
        for (std::size_t i = k; i < img.values.size(); i += 4) {
            a += img.values[i];
            b += ref.values[i];
        }
        out.meanRatio[k] = a / b;
    }
    double num = 0, den = 0;
    for (std::size_t i = 0; i < img.values.size(); ++i) {
        if (i % 4 == 3) continue;
        num += (img.values[i] - double(ref.values[i])) * (img.values[i] - double(ref.values[i]));
        den += double(ref.values[i]) * ref.values[i];
    }
    out.relRmse = std::sqrt(num / den);
    std::printf("%-28s mean ratio R %.5f G %.5f B %.5f A %.5f, relative RMSE %.4f\n", c.name, out.meanRatio[0],
                out.meanRatio[1], out.meanRatio[2], out.meanRatio[3], out.relRmse);
    return out;
}

const Vec3 kSun = normalize(Vec3(0.3, 0.8, 0.52)), kRim = normalize(Vec3(-0.9, 0.2, -0.4));

// Shadow rays are exact here (nearest: chord × value), so the only error left is the
// camera step (h = 0.2 voxel, jittered): measured ≤ 0.067 % in the means and ≤ 0.88 %
// relative RMSE; the bounds are 3× that, where dropping any factor is off by 20 % or more.
void expectAgrees(const Comparison& r) {
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(r.meanRatio[k], 1.0, 2e-3) << "channel " << k;
    EXPECT_LT(r.relRmse, 0.027);
}

TEST(Radiometry, IrradianceOtherThanOneScalesPerChannel) {
    Case c;
    c.name = "irradiance (2, 0.5, 1.5)";
    c.lights = std::vector<Light>{{kSun, Rgb(2.0, 0.5, 1.5)}};
    expectAgrees(compare(c));
}

TEST(Radiometry, TwoLightsSum) {
    Case c;
    c.name = "two lights, g = 0.5";
    c.g = 0.5;
    c.lights = std::vector<Light>{{kSun, Rgb(3.0)}, {kRim, Rgb(0.7, 1.1, 0.4)}};
    expectAgrees(compare(c));
}

TEST(Radiometry, ChromaticSigmaTakesThePerChannelBranch) {
    Case c;
    c.name = "chromatic sigma_a, sigma_s";
    c.sigmaA = Rgb(0.3, 0.0, 0.9);
    c.sigmaS = Rgb(0.4, 1.5, 2.5);
    c.lights = std::vector<Light>{{kSun, Rgb(3.0)}};
    expectAgrees(compare(c));
}

TEST(Radiometry, DensityScaleMultipliesTheGrid) {
    Case c;
    c.name = "voxels 0.4, density_scale 2.5";
    c.voxelValue = 0.4f;
    c.densityScale = 2.5;
    c.lights = std::vector<Light>{{kSun, Rgb(3.0)}};
    expectAgrees(compare(c));
}

TEST(Radiometry, BackgroundShowsThroughAndAlphaIsOne) {
    Case c;
    c.name = "background (0.3, 0.2, 0.1)";
    c.lights = std::vector<Light>{{kSun, Rgb(1.0)}};
    c.background = Rgb(0.3, 0.2, 0.1);
    const Comparison r = compare(c);
    expectAgrees(r);
    EXPECT_EQ(r.meanRatio[3], 1.0);  // opaque: A = 1 everywhere, in both
}

TEST(Radiometry, AlphaIsCoverageWithBlackBackground) {
    Case c;
    c.name = "alpha, chromatic extinction";
    c.sigmaA = Rgb(0.5, 0.1, 0.0);
    c.sigmaS = Rgb(0.5, 1.0, 2.0);
    c.lights = std::vector<Light>{{kSun, Rgb(2.0)}};
    const Comparison r = compare(c);
    expectAgrees(r);
    EXPECT_NEAR(r.meanRatio[3], 1.0, 2e-3);  // A = 1 − mean_rgb T
}

// model.md §6: early termination (camera and shadow rays) changes a pixel by at most
// min_T · (max(σs/σt) · Σ p_max E + max background): the camera cut drops at most that
// much, the shadow cut (which keeps T_l < min_T) adds at most that much. Shadow rays
// must stop on the smallest σt: stopping on the largest cut red's T_l while it still
// carried light (+26 % mean red with σs = (0.1, 0.5, 2)).
TEST(Radiometry, TerminationBiasWithinTheContractsBound) {
    auto grid = test::makeBox({0, 0, 0}, {23, 23, 23}, 1.0f);
    const LoadedVolume v = test::loadThroughFile(grid, "termination-box.vdb");
    for (const Rgb& sigmaS : {Rgb(0.1, 0.5, 2.0), Rgb(1.5)}) {  // chromatic; grey where both cuts fire
        RenderSettings s;
        s.medium.sigma_s = sigmaS;
        s.camera.width = 96;
        s.camera.height = 64;
        RenderOptions o;
        o.threads = 2;
        RenderSettings off = s;
        off.render.min_transmittance = 0;
        const Image cut = renderImage(s, *v.medium, o).image, full = renderImage(off, *v.medium, o).image;
        const double minT = 1e-4, pMax = 1 / (4 * kPiRef);  // g = 0; albedo 1; one light, E = 3
        const double bound = minT * (1.0 * pMax * 3.0 + 0.0);
        double worst = 0, sumCut = 0, sumFull = 0;
        for (std::size_t i = 0; i < cut.values.size(); ++i) {
            if (i % 4 == 3) continue;
            worst = std::max(worst, double(std::abs(cut.values[i] - full.values[i])));
            if (i % 4 == 0) {
                sumCut += cut.values[i];
                sumFull += full.values[i];
            }
        }
        std::printf("termination, sigma_s (%g, %g, %g): worst |difference| %.3e (bound %.3e), mean red %.6f vs %.6f\n",
                    sigmaS.x, sigmaS.y, sigmaS.z, worst, bound, sumCut / (96 * 64), sumFull / (96 * 64));
        EXPECT_LE(worst, bound + 1e-7);  // + float rounding of the pixels
    }
}

}  // namespace
}  // namespace vdbmarch
