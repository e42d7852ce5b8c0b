// --deep through the real binary, checked by code that shares nothing with the renderer's
// accumulation: OpenEXR's own flattening (CompositeDeepScanLine) against the flat beauty,
// sample counts against the bound the deep opacity sets, and a holdout by OIIO
// (ImageBufAlgo::deep_holdout, then flatten) against the test's own integral of the
// image equation along rays that stop at the holdout's depth.
#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

#include "cli/PipelineTestSupport.h"
#include "support/ReferencePhase.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;

/// A flat EXR's R, G, B, A as OpenEXR reads them (data window, row-major).
struct Flat {
    int x = 0, y = 0, width = 0, height = 0;
    std::vector<float> rgba;
    const float* at(int i, int j) const { return &rgba[(std::size_t(j) * width + i) * 4]; }
};

/// An RGBA float buffer over data window `dw`.
Flat flatOver(const Imath::Box2i& dw) {
    Flat f{dw.min.x, dw.min.y, dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1, {}};
    f.rgba.resize(std::size_t(f.width) * f.height * 4);
    return f;
}

/// `f`'s R, G, B, A as OpenEXR slices addressed by absolute pixel.
Imf::FrameBuffer slicesOf(Flat& f) {
    Imf::FrameBuffer fb;
    const std::ptrdiff_t origin = (std::ptrdiff_t(f.y) * f.width + f.x) * 4;
    const char* names[4] = {"R", "G", "B", "A"};
    for (int c = 0; c < 4; ++c)
        fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(f.rgba.data() + c - origin), 4 * sizeof(float),
                                       4 * sizeof(float) * std::size_t(f.width)));
    return fb;
}

/// A box of density 1 on voxels [0, n]³ of 0.1 world units, written as `path`.
void writeBox(const std::string& path, int n) {
    auto grid = test::makeBox({0, 0, 0}, {n, n, n}, 1.0f);
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    test::writeGridFile(path, grid);
}

Flat flatOf(const std::string& path) {
    Imf::InputFile in(path.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    Flat f = flatOver(dw);
    const Imf::FrameBuffer fb = slicesOf(f);
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return f;
}

/// A deep EXR flattened by OpenEXR itself (Imf::CompositeDeepScanLine: sorted front to back,
/// composited by its DeepCompositing), into the same layout.
Flat flattenedByOpenExr(const std::string& path) {
    Imf::DeepScanLineInputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    Flat f = flatOver(dw);
    Imf::CompositeDeepScanLine comp;
    comp.addSource(&file);
    const Imf::FrameBuffer fb = slicesOf(f);
    comp.setFrameBuffer(fb);
    comp.readPixels(dw.min.y, dw.max.y);
    return f;
}

/// Sample counts per pixel of a deep EXR, as OpenEXR reads them.
std::vector<unsigned> countsOf(const std::string& path, int* width = nullptr) {
    Imf::DeepScanLineInputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    std::vector<unsigned> counts(std::size_t(w) * h);
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, (char*)(counts.data() - (std::ptrdiff_t(dw.min.y) * w + dw.min.x)),
                                         sizeof(unsigned), sizeof(unsigned) * std::size_t(w)));
    file.setFrameBuffer(fb);
    file.readPixelSampleCounts(dw.min.y, dw.max.y);
    if (width) *width = w;
    return counts;
}

/// Worst |deep − flat| per channel over all pixels, relative to max(|flat|, floor).
double worstGap(const Flat& a, const Flat& b, int channels, double floor) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    double worst = 0;
    for (std::size_t p = 0; p < a.rgba.size(); ++p) {
        if (int(p % 4) >= channels) continue;
        worst = std::max(worst, std::abs(double(a.rgba[p]) - b.rgba[p]) / std::max(std::abs(double(b.rgba[p])), floor));
    }
    return worst;
}

struct Blob {
    test::CliScratch dir;
    std::string vdb = dir.file("blob.vdb"), flat = dir.file("flat.exr"), deep = dir.file("deep.exr");
    Blob() { test::writeMovingBlob(vdb, 4); }
    std::string render(const std::string& flags, int expect = 0) const {
        std::string err;
        EXPECT_EQ(test::runCli("render " + q(vdb) + " --res 56x32 -o " + q(flat) + " --deep " + q(deep) + " " + flags,
                               nullptr, &err),
                  expect)
            << flags << "\n" << err;
        return err;
    }
};

TEST(DeepOutput, OpenExrsFlatteningGivesBackTheBeautyAtOneSample) {
    Blob b;
    for (const char* flags : {"--sigma-s 2", "--sigma-s 2 --traversal dda --threads 1", "--sigma-s 3 --deep-opacity 0.1",
                              "--sigma-s 1.5 --emission-grid density --emission-scale 0.4",
                              "--sigma-s 2 --background 0.1,0.2,0.3", "--sigma-a 0.3 --sigma-s 0.5,1.5,3",
                              "--sigma-s 2 --crop 10,4,50,29"}) {
        b.render(flags);
        const Flat deep = flattenedByOpenExr(b.deep), flat = flatOf(b.flat);
        const bool chromatic = contains(flags, "0.5,1.5,3");
        const double rgb = worstGap(deep, flat, 3, 1e-3);
        const double alpha = chromatic ? 0 : worstGap(deep, flat, 4, 1e-3);
        std::printf("%-58s flattened vs flat: RGB %.2e, RGBA %.2e\n", flags, rgb, alpha);
        EXPECT_LT(rgb, 1e-5) << flags;
        if (!chromatic) {
            EXPECT_LT(alpha, 1e-5) << flags;  // the flat alpha where σ is grey
        }
    }
}

TEST(DeepOutput, StrataMergeWithinTheDocumentedBound) {
    Blob b;
    for (const char* flags : {"--sigma-s 2 --spp 4", "--sigma-s 2 --spp 9 --seed 3", "--sigma-s 1.5 --spp 4 --emission-grid density"}) {
        b.render(flags);
        const Flat deep = flattenedByOpenExr(b.deep), flat = flatOf(b.flat);
        const double gap = worstGap(deep, flat, 4, 1e-3);
        std::printf("%-50s flattened vs flat: RGBA %.2e\n", flags, gap);
        EXPECT_LT(gap, 1e-5) << flags;  // docs/compositing.md: 1e-5 (model.md §9 allows 1e-3)
    }
}

// A homogeneous box (nearest: density exactly 1 inside): each sample gathers at most the
// deep opacity δ, and a sample and the next step together exceed it, so a pixel whose T
// falls to T∞ has between ln(1/T∞)/−ln(1−δ) and 1 + ln(1/T∞)/−ln(1−δ+α) samples, α the
// opacity of one step.
TEST(DeepOutput, SampleCountsFollowTheDeepOpacity) {
    test::CliScratch dir;
    const std::string vdb = dir.file("box.vdb"), flat = dir.file("flat.exr"), deep = dir.file("deep.exr");
    writeBox(vdb, 19);
    const double sigma = 0.4, step = 0.1, h = step * 0.1, alphaStep = 1 - std::exp(-sigma * h);  // α < δ
    for (const double delta : {0.02, 0.1}) {
        std::string err;
        ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 40x30 --interpolation nearest --sigma-s 0.4 --step 0.1 "
                               "--min-transmittance 0 --deep-opacity " + std::to_string(delta) + " --deep " + q(deep) +
                               " -o " + q(flat), nullptr, &err),
                  0)
            << err;
        const Flat image = flatOf(flat);
        int width = 0;
        const std::vector<unsigned> counts = countsOf(deep, &width);
        int checked = 0;
        unsigned most = 0;
        for (std::size_t p = 0; p < counts.size(); ++p) {
            const double T = 1 - image.rgba[p * 4 + 3];
            most = std::max(most, counts[p]);
            if (T > 0.999) {
                EXPECT_LE(counts[p], 1u) << p;
                continue;
            }
            const double lo = std::log(1 / T) / -std::log(1 - delta), hi = 1 + std::log(1 / T) / -std::log(1 - delta + alphaStep);
            EXPECT_GE(counts[p] + 1e-6, std::floor(lo)) << "pixel " << p << " T " << T;
            EXPECT_LE(counts[p], std::ceil(hi)) << "pixel " << p << " T " << T;
            ++checked;
        }
        std::printf("deep opacity %.2f: %d pixels checked, most samples in a pixel %u\n", delta, checked, most);
        EXPECT_GT(checked, 300);
    }
}

/// The test's own integral of model.md §5 along a ray through the box [lo, hi]³ (world,
/// density 1, nearest) lit by one directional light, stopped at distance `stop`: fine
/// midpoint quadrature with the shadow depth in closed form.
void referenceTo(const Vec3& eye, const Vec3& w, double lo, double hi, double sigma, const Vec3& light, double E,
                 double stop, double& L, double& T) {
    double t0 = 0, t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
        double ta = (lo - eye[a]) / w[a], tb = (hi - eye[a]) / w[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
    }
    L = 0;
    T = 1;
    if (!(t1 > t0)) return;
    t1 = std::min(t1, stop);
    if (!(t1 > t0)) return;
    const int n = 20000;
    const double dt = (t1 - t0) / n, phase = test::hgReference(0, dot(light, w));
    for (int k = 0; k < n; ++k) {
        const Vec3 x = eye + w * (t0 + (k + 0.5) * dt);
        double exit = 1e300;
        for (int a = 0; a < 3; ++a)
            if (light[a] != 0) exit = std::min(exit, ((light[a] > 0 ? hi : lo) - x[a]) / light[a]);
        L += std::exp(-sigma * (k + 0.5) * dt) * sigma * phase * E * std::exp(-sigma * exit) * dt;
    }
    T = std::exp(-sigma * (t1 - t0));
}

TEST(DeepOutput, AHoldoutAtDepthMatchesRaysThatStopThere) {
    test::CliScratch dir;
    const std::string vdb = dir.file("box.vdb"), flat = dir.file("flat.exr"), deep = dir.file("deep.exr");
    writeBox(vdb, 15);
    const Vec3 eye(0.75, 1.0, 4.0), lookat(0.75, 0.75, 0.75), light = normalize(Vec3(0.3, 0.8, 0.52));
    const int W = 32, H = 24;
    const double sigma = 1.5, lo = -0.05, hi = 1.55;
    std::string err;
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 32x24 --eye 0.75,1,4 --lookat 0.75,0.75,0.75 --fov 30 "
                           "--interpolation nearest --sigma-s 1.5 --step 0.2 --min-transmittance 0 --light 0.3,0.8,0.52,3 "
                           "--deep " + q(deep) + " -o " + q(flat), nullptr, &err),
              0)
        << err;
    // The holdout: an opaque deep sample per pixel at a depth inside the box, 40 % of the
    // way through each ray's chord.
    OIIO::ImageBuf volume(deep);
    ASSERT_TRUE(volume.read(0, 0, true)) << volume.geterror();
    ASSERT_TRUE(volume.deep());
    OIIO::ImageSpec spec(W, H, 6, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "Z", "ZBack"};
    spec.z_channel = 4;
    spec.alpha_channel = 3;
    spec.deep = true;
    OIIO::ImageBuf holdout(spec);
    const Vec3 fwd = normalize(lookat - eye), right = normalize(cross(fwd, Vec3(0, 1, 0))), up = cross(right, fwd);
    const double tx = std::tan(30 * test::kPiRef / 360), ty = tx * H / W;
    std::vector<double> stop(W * H, 0);
    std::vector<Vec3> dirs(W * H);
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const Vec3 w = normalize(fwd + right * ((2 * (i + 0.5) / W - 1) * tx) + up * ((1 - 2 * (j + 0.5) / H) * ty));
            double t0 = 0, t1 = 1e300;
            for (int a = 0; a < 3; ++a) {
                double ta = (lo - eye[a]) / w[a], tb = (hi - eye[a]) / w[a];
                if (ta > tb) std::swap(ta, tb);
                t0 = std::max(t0, ta);
                t1 = std::min(t1, tb);
            }
            const std::size_t p = std::size_t(j * W + i);
            dirs[p] = w;
            stop[p] = t1 > t0 ? t0 + 0.4 * (t1 - t0) : 10.0;
            holdout.set_deep_samples(i, j, 0, 1);
            const float values[6] = {0, 0, 0, 1, float(stop[p]), float(stop[p])};
            for (int c = 0; c < 6; ++c) holdout.set_deep_value(i, j, 0, c, 0, values[c]);
        }
    const OIIO::ImageBuf held = OIIO::ImageBufAlgo::deep_holdout(volume, holdout);
    ASSERT_FALSE(held.has_error()) << held.geterror();
    const OIIO::ImageBuf composited = OIIO::ImageBufAlgo::flatten(held);
    ASSERT_FALSE(composited.has_error()) << composited.geterror();
    double worstL = 0, worstA = 0, sumL = 0, sumRef = 0;
    int inside = 0;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const std::size_t p = std::size_t(j * W + i);
            double L, T;
            referenceTo(eye, dirs[p], lo, hi, sigma, light, 3.0, stop[p], L, T);
            const double gotL = composited.getchannel(i, j, 0, 0), gotA = composited.getchannel(i, j, 0, 3);
            if (T < 1) ++inside;
            worstL = std::max(worstL, std::abs(gotL - L));
            worstA = std::max(worstA, std::abs(gotA - (1 - T)));
            sumL += gotL;
            sumRef += L;
        }
    // The samples' edges lie on the camera step h = 0.02, not on the box's faces nor on the
    // holdout's depth (inside a sample OIIO splits by the exponential rule): each pixel may
    // be off by what one step holds, σs·p·E·h of light and 1 − e^−σh of opacity.
    const double h = 0.2 * 0.1, stepL = sigma * (1 / (4 * test::kPiRef)) * 3.0 * h, stepA = 1 - std::exp(-sigma * h);
    std::printf("holdout at 40%% of each chord: %d pixels in the box; worst |L| %.5f (one step %.5f), worst |alpha| "
                "%.5f (one step %.5f), mean L ratio %.5f\n",
                inside, worstL, stepL, worstA, stepA, sumL / sumRef);
    EXPECT_GT(inside, 200);
    EXPECT_LT(worstL, stepL);
    EXPECT_LT(worstA, stepA);
    EXPECT_NEAR(sumL / sumRef, 1.0, 0.01);
}

TEST(DeepOutput, BothOrNeitherAndOneLineErrors) {
    Blob b;
    std::string err = b.render("--deep-opacity 0", 2);
    EXPECT_TRUE(test::isOneErrorLine(err)) << err;
    EXPECT_TRUE(contains(err, "--deep-opacity 0: expected a value in (0, 1]")) << err;
    err = b.render("--deep-opacity 1.5", 2);
    EXPECT_TRUE(contains(err, "(0, 1]")) << err;
    std::string e1;
    EXPECT_EQ(test::runCli("render " + q(b.vdb) + " -o " + q(b.flat) + " --deep ''", nullptr, &e1), 2);
    EXPECT_TRUE(contains(e1, "--deep: an empty value")) << e1;  // docs/cli.md: one rule for empty values
    std::string e2;
    EXPECT_EQ(test::runCli("render " + q(b.vdb) + " -o " + q(b.flat) + " --deep " + q(b.dir.file("d.png")), nullptr, &e2), 2);
    EXPECT_TRUE(contains(e2, "--deep")) << e2;
    EXPECT_EQ(test::runCli("render " + q(b.vdb) + " -o " + q(b.flat) + " --deep " + q(b.flat), nullptr, &e2), 2);
    EXPECT_TRUE(contains(e2, "same file as -o")) << e2;
    EXPECT_EQ(test::runCli("render " + q(b.vdb) + " -o " + q(b.flat) + " --deep " + q(b.dir.file("no/such/d.exr")), nullptr, &e2), 4);
    EXPECT_TRUE(test::isOneErrorLine(e2)) << e2;
    EXPECT_FALSE(std::filesystem::exists(b.flat)) << "neither output when one cannot be written";
    // A render refused after loading leaves neither file either.
    EXPECT_EQ(test::runCli("render " + q(b.vdb) + " -o " + q(b.flat) + " --deep " + q(b.deep) + " --half --background 70000",
                           nullptr, &e2),
              2);
    EXPECT_FALSE(std::filesystem::exists(b.flat));
    EXPECT_FALSE(std::filesystem::exists(b.deep));
    EXPECT_TRUE(test::filesContaining(b.dir.path(), "vdbmarch-tmp").empty());
}

// docs/compositing.md's command: oiiotool flattens the deep file back to the beauty.
TEST(DeepOutput, OiiotoolFlattensItToo) {
    Blob b;
    b.render("--sigma-s 2 --spp 2");
    const std::string again = b.dir.file("again.exr");
    std::string out;
    ASSERT_EQ(test::shell("oiiotool " + q(b.deep) + " --flatten -o " + q(again), &out), 0) << out;
    const double gap = worstGap(flatOf(again), flatOf(b.flat), 4, 1e-3);
    std::printf("oiiotool --flatten vs flat: RGBA %.2e\n", gap);
    EXPECT_LT(gap, 1e-5);
}

// One band of deep samples at its worst is budgeted before loading, with the film.
TEST(DeepOutput, ABandCountsAgainstTheMemoryBudget) {
    Blob b;
    const std::string run = "VDBMARCH_MEMORY_BUDGET=300M " + std::string(VDBMARCH_BINARY) + " render " + q(b.vdb) +
                            " --res 1000x1000 --crop 0,0,8,8 -o " + q(b.flat);
    std::string said;
    EXPECT_EQ(test::shell(run, &said), 0) << said;  // 32 MB of film and EXR buffer
    // + 3 copies of 16 rows x 1000 pixels x 512 samples x 24 bytes: 590 MB.
    EXPECT_EQ(test::shell(run + " --deep " + q(b.deep), &said), 2);
    EXPECT_TRUE(contains(said, "a band of deep samples")) << said;
    EXPECT_TRUE(test::isOneErrorLine(said)) << said;
    EXPECT_FALSE(std::filesystem::exists(b.deep));
}

TEST(DeepOutput, ASequenceWritesOneDeepFilePerFrame) {
    test::CliScratch dir;
    for (int f : {1, 2}) test::writeMovingBlob(dir.file("blob." + std::to_string(f) + ".vdb"), f);
    const std::string cmd = "render " + q(dir.file("blob.#.vdb")) + " --res 24x16 -o " + q(dir.file("o.#.exr"));
    std::string err;
    ASSERT_EQ(test::runCli(cmd + " --deep " + q(dir.file("d.#.exr")), nullptr, &err), 0) << err;
    for (int f : {1, 2}) {
        const std::string flat = dir.file("o." + std::to_string(f) + ".exr"), deep = dir.file("d." + std::to_string(f) + ".exr");
        EXPECT_LT(worstGap(flattenedByOpenExr(deep), flatOf(flat), 4, 1e-3), 1e-5) << f;
    }
    EXPECT_EQ(test::runCli(cmd + " --deep " + q(dir.file("d.exr")), nullptr, &err), 2);
    EXPECT_TRUE(contains(err, "need a frame field in the deep output too")) << err;
}

TEST(DeepOutput, EmptyGridsAndSkipExisting) {
    test::CliScratch dir;
    const std::string vdb = dir.file("empty.vdb"), flat = dir.file("o.exr"), deep = dir.file("d.exr");
    test::writeGridFile(vdb, test::makeEmptyDensity());
    std::string err;
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 8x6 --background 0.25 --deep " + q(deep) + " -o " + q(flat), nullptr, &err), 0)
        << err;
    const std::vector<unsigned> counts = countsOf(deep);
    for (const unsigned c : counts) EXPECT_EQ(c, 1u);  // the background alone
    const Flat back = flattenedByOpenExr(deep);
    for (std::size_t p = 0; p < back.rgba.size(); ++p) EXPECT_FLOAT_EQ(back.rgba[p], p % 4 == 3 ? 1.0f : 0.25f);
    // --skip-existing leaves a complete pair alone, renders again when the deep file is gone.
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 8x6 --background 0.25 --deep " + q(deep) + " -o " + q(flat) +
                           " --skip-existing -v", nullptr, &err), 0);
    EXPECT_TRUE(contains(err, "skipped")) << err;
    std::filesystem::remove(deep);
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 8x6 --background 0.25 --deep " + q(deep) + " -o " + q(flat) +
                           " --skip-existing -v", nullptr, &err), 0);
    EXPECT_FALSE(contains(err, "skipped")) << err;
    EXPECT_TRUE(std::filesystem::exists(deep));
    // Another deep opacity is another deep file.
    ASSERT_EQ(test::runCli("render " + q(vdb) + " --res 8x6 --background 0.25 --deep " + q(deep) + " -o " + q(flat) +
                           " --deep-opacity 0.05 --skip-existing -v", nullptr, &err), 0);
    EXPECT_FALSE(contains(err, "skipped")) << err;
}

}  // namespace
}  // namespace vdbmarch
