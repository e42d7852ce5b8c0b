// model.md §9's layers against closed forms written here (support/ReferenceBox.h): each
// light's layer is single scattering from that light alone, transmittance and background
// are T(0,∞) and T·background, Z is where the closed-form T falls to one half; and the
// sums, with the beauty's bits unchanged by asking for layers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "support/ReferenceBox.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/EngineError.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/film/Layers.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "support/LoadedFields.h"

namespace vdbmarch {
namespace {

constexpr double kVoxel = 0.1;
constexpr int kLo = 0, kHi = 15;  // with nearest, density exactly rho on [-0.05, 1.55]³
constexpr double kBoxLo = (kLo - 0.5) * kVoxel, kBoxHi = (kHi + 0.5) * kVoxel;
constexpr int W = 40, H = 30;
constexpr double kFov = 50;  // the box fills half the frame: empty pixels too
const Vec3 kEye(0.75, 1.1, 4.0), kLookat(0.75, 0.75, 0.75);
const Vec3 kSun = normalize(Vec3(0.3, 0.8, 0.52)), kRim = normalize(Vec3(-0.9, 0.2, -0.4));

const SparseField& box() {
    static const LoadedVolume v = [] {
        auto grid = test::makeBox({kLo, kLo, kLo}, {kHi, kHi, kHi}, 1.0f);
        grid->setTransform(openvdb::math::Transform::createLinearTransform(kVoxel));
        return test::loadThroughFile(grid, "layers-box.vdb", Interpolation::Nearest);
    }();
    return test::sparseOf(v);
}

RenderSettings settingsWith(const std::vector<test::BoxLight>& lights, const Rgb& sigmaA, const Rgb& sigmaS,
                            const Rgb& background, int spp) {
    RenderSettings s;
    s.camera.eye = kEye;
    s.camera.lookat = kLookat;
    s.camera.fov = kFov;
    s.camera.width = W;
    s.camera.height = H;
    s.medium.sigma_a = sigmaA;
    s.medium.sigma_s = sigmaS;
    s.lights.clear();
    for (const auto& l : lights) s.lights.push_back(DirectionalLightSpec{l.dir, l.E});
    s.background = background;
    s.render.step = 0.2;
    s.render.spp = spp;
    s.render.interpolation = Interpolation::Nearest;
    s.render.min_transmittance = 0;
    return s;
}

/// The unit world direction of sample s of pixel (i, j), re-derived (model.md §4).
Vec3 rayOf(int i, int j, int s, int spp) {
    const Vec3 fwd = normalize(kLookat - kEye), right = normalize(cross(fwd, Vec3(0, 1, 0))), up = cross(right, fwd);
    const double tx = std::tan(kFov * test::kPiRef / 360), ty = tx * H / W;
    int rows = 1;
    for (int a = 1; a * a <= spp; ++a)
        if (spp % a == 0) rows = a;
    const int cols = spp / rows;
    const double px = i + ((s % cols) + 0.5) / cols, py = j + ((s / cols) + 0.5) / rows;
    return normalize(fwd + right * ((2 * px / W - 1) * tx) + up * ((1 - 2 * py / H) * ty));
}

/// The closed form of each light alone, per pixel: RGB means over the samples.
struct Reference {
    std::vector<std::vector<Rgb>> light;  // [light][pixel]
    std::vector<Rgb> T;
};

Reference referenceOf(const std::vector<test::BoxLight>& lights, const Rgb& sigmaA, const Rgb& sigmaS, int spp) {
    Reference r;
    r.light.assign(lights.size(), std::vector<Rgb>(W * H, Rgb(0.0)));
    r.T.assign(W * H, Rgb(0.0));
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i)
            for (int s = 0; s < spp; ++s) {
                const Vec3 w = rayOf(i, j, s, spp);
                for (std::size_t l = 0; l < lights.size(); ++l) {
                    Rgb L, T;
                    test::boxRay(kEye, w, kBoxLo, kBoxHi, 1.0, sigmaA, sigmaS, 0, {lights[l]}, L, T);
                    r.light[l][std::size_t(j * W + i)] += L / double(spp);
                    if (l == 0) r.T[std::size_t(j * W + i)] += T / double(spp);
                }
            }
    return r;
}

/// Relative RMSE and mean ratio of film channels `layer`.R/G/B against `ref`.
void expectMatches(const Image& img, const std::string& layer, const std::vector<Rgb>& ref) {
    const int c0 = img.channelIndex(layer + ".R");
    ASSERT_GE(c0, 0) << layer;
    double num = 0, den = 0, a = 0, b = 0;
    for (int p = 0; p < W * H; ++p)
        for (int c = 0; c < 3; ++c) {
            const double v = img.pixel(p % W, p / W)[c0 + c], r = ref[std::size_t(p)][c];
            num += (v - r) * (v - r);
            den += r * r;
            a += v;
            b += r;
        }
    std::printf("layer %-14s relative RMSE %.5f, mean ratio %.5f\n", layer.c_str(), std::sqrt(num / den), a / b);
    // The camera step's error alone (exact shadow rays; Radiometry_test's bounds).
    EXPECT_LT(std::sqrt(num / den), 0.027) << layer;
    EXPECT_NEAR(a / b, 1.0, 2e-3) << layer;
}

LayerRequest allOf(std::size_t lights) {
    LayerRequest r;
    r.scatter = r.emission = r.background = r.transmittance = r.z = true;
    for (std::size_t l = 0; l < lights; ++l) r.lights.push_back(int(l));
    return r;
}

TEST(Layers, EachLightsLayerIsThatLightsClosedForm) {
    const std::vector<test::BoxLight> lights = {{kSun, Rgb(2.0, 0.5, 1.5)}, {kRim, Rgb(0.7, 1.1, 0.4)}};
    const Rgb sigmaA(0.3, 0.0, 0.9), sigmaS(0.4, 1.5, 2.5), bg(0.3, 0.2, 0.1);
    RenderSettings s = settingsWith(lights, sigmaA, sigmaS, bg, 4);
    RenderOptions o;
    o.threads = 2;
    o.layers = allOf(2);
    const Image img = renderImage(s, box(), o).image;
    const Reference ref = referenceOf(lights, sigmaA, sigmaS, 4);
    expectMatches(img, "light0", ref.light[0]);
    expectMatches(img, "light1", ref.light[1]);
    expectMatches(img, "transmittance", ref.T);
    std::vector<Rgb> through(ref.T.size());
    for (std::size_t p = 0; p < through.size(); ++p) through[p] = ref.T[p] * bg;
    expectMatches(img, "background", through);
}

TEST(Layers, AddUpToTheBeautyWhoseBitsDoNotChange) {
    const std::vector<test::BoxLight> lights = {{kSun, Rgb(3.0)}, {kRim, Rgb(0.7, 1.1, 0.4)}, {-kSun, Rgb(0.5)}};
    for (const Rgb& sigmaS : {Rgb(1.2), Rgb(0.4, 1.5, 2.5)}) {
        RenderSettings s = settingsWith(lights, Rgb(0.2), sigmaS, Rgb(0.05, 0.1, 0.2), 2);
        s.render.interpolation = Interpolation::Trilinear;
        s.render.min_transmittance = 1e-4;
        RenderOptions o;
        o.threads = 2;
        RenderSettings plainSettings = s;
        const Image plain = renderImage(plainSettings, box(), o).image;
        o.layers = allOf(3);
        const Image img = renderImage(s, box(), o).image;
        ASSERT_EQ(img.channelCount(), 4 + 3 * 7 + 1);  // scatter, 3 lights, emission, background, T; Z
        double worstSum = 0, worstBeauty = 0;
        for (int p = 0; p < W * H; ++p) {
            const float* px = img.pixel(p % W, p / W);
            const float* beauty = plain.pixel(p % W, p / W);
            EXPECT_EQ(std::memcmp(px, beauty, 4 * sizeof(float)), 0) << "pixel " << p;
            for (int c = 0; c < 3; ++c) {
                const auto at = [&](const char* layer) { return double(px[img.channelIndex(std::string(layer) + "RGB"[c])]); };
                const double lights3 = at("light0.") + at("light1.") + at("light2.");
                worstSum = std::max(worstSum, std::abs(at("scatter.") - lights3) / std::max(at("scatter."), 1e-6));
                const double rebuilt = at("scatter.") + at("emission.") + at("background.");
                worstBeauty = std::max(worstBeauty, std::abs(px[c] - rebuilt) / std::max(double(px[c]), 1e-6));
                EXPECT_EQ(at("emission."), 0.0);
            }
        }
        std::printf("sigma_s (%g, %g, %g): worst |scatter - sum of lights| %.2e, |RGB - layers| %.2e (relative)\n",
                    sigmaS.x, sigmaS.y, sigmaS.z, worstSum, worstBeauty);
        EXPECT_LT(worstSum, 1e-6);  // float rounding of four values
        EXPECT_LT(worstBeauty, 1e-6);
    }
}

/// The ray's world entry into and exit from the box, or false.
bool clipBox(const Vec3& w, double& t0, double& t1) {
    t0 = 0;
    t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
        double ta = (kBoxLo - kEye[a]) / w[a], tb = (kBoxHi - kEye[a]) / w[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    return t1 > t0;
}

// Z: T(t) = exp(−σt (t − t_in)) per channel inside the box; the distance where its RGB
// mean is one half comes from bisection here, and the renderer's Z, taken at the steps,
// lies within one step h = 0.2 voxels = 0.02 of it; rays whose T never falls to 0.5 hold the largest float.
TEST(Layers, ZIsWhereTheMeanTransmittanceFallsToOneHalf) {
    const Rgb sigmaA(0.2, 0.0, 0.6), sigmaS(0.3, 1.2, 2.0), sigmaT = sigmaA + sigmaS;
    RenderSettings s = settingsWith({{kSun, Rgb(1.0)}}, sigmaA, sigmaS, Rgb(0.0), 1);
    RenderOptions o;
    o.layers.z = true;
    const Image img = renderImage(s, box(), o).image;
    const int z = img.channelIndex("Z");
    ASSERT_GE(z, 0);
    const auto meanT = [&](double depth) {
        return (std::exp(-sigmaT.x * depth) + std::exp(-sigmaT.y * depth) + std::exp(-sigmaT.z * depth)) / 3;
    };
    int hits = 0, empty = 0;
    double worst = 0;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const float got = img.pixel(i, j)[z];
            double t0, t1;
            const Vec3 w = rayOf(i, j, 0, 1);
            const double chordT = clipBox(w, t0, t1) ? meanT(t1 - t0) : 1.0;
            if (chordT > 0.5 + 0.02) {
                EXPECT_EQ(got, kEmptyZ) << i << "," << j;
                ++empty;
                continue;
            }
            if (chordT > 0.5 - 0.02) continue;  // within a step of the exit: either is right
            double lo = 0, hi = t1 - t0;
            for (int it = 0; it < 100; ++it) (meanT(0.5 * (lo + hi)) > 0.5 ? lo : hi) = 0.5 * (lo + hi);
            const double expected = t0 + lo;
            worst = std::max(worst, std::abs(got - expected));
            EXPECT_NEAR(got, expected, 0.2 * kVoxel + 1e-5) << i << "," << j;
            ++hits;
        }
    std::printf("Z: %d pixels against the closed form (worst %.5f, step %.3f), %d empty\n", hits, worst, 0.2 * kVoxel, empty);
    EXPECT_GT(hits, 200);
    EXPECT_GT(empty, 100);
}

TEST(Layers, ALayerOfALightTheSceneLacksIsRefused) {
    RenderSettings s = settingsWith({{kSun, Rgb(1.0)}}, Rgb(0.0), Rgb(1.0), Rgb(0.0), 1);
    RenderOptions o;
    o.layers.lights = {1};
    try {
        renderImage(s, box(), o);
        FAIL() << "rendered a layer for light 1 of 1";
    } catch (const EngineError& e) {
        EXPECT_EQ(e.problem(), EngineProblem::LayerOfMissingLight);
        EXPECT_EQ(e.kind(), ErrorKind::Usage);
    }
}

}  // namespace
}  // namespace vdbmarch
