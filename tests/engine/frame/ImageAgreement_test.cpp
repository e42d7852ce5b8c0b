// Whole-image properties: the two traversals agree, threads do not change a bit, and
// the image is a property of the medium, not of its voxelisation or placement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "support/ScopedBudget.h"
#include "support/ImageCompare.h"
#include "support/TestVolumes.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "support/LoadedFields.h"

namespace vdbmarch {
namespace {

using openvdb::Vec3d;
using openvdb::math::Transform;

RenderSettings blobScene() {
    RenderSettings s;
    s.camera.eye = Vec3(0.4, 0.3, 3.2);
    s.camera.lookat = Vec3(0, 0, 0);
    s.camera.width = 72;
    s.camera.height = 54;
    s.medium.sigma_s = Rgb(3.0, 4.0, 5.0);
    s.medium.sigma_a = Rgb(0.5);
    s.medium.g = 0.4;
    s.lights = {DirectionalLightSpec{normalize(Vec3(0.3, 0.8, 0.52)), Rgb(3.0)},
                DirectionalLightSpec{normalize(Vec3(-1, 0.2, -0.3)), Rgb(1.0, 0.5, 0.25)}};
    return s;
}

const LoadedVolume& blob(double voxel) {
    static std::map<double, LoadedVolume> cache;
    auto it = cache.find(voxel);
    if (it == cache.end()) {
        auto grid = test::sampleFunction(Transform::createLinearTransform(voxel), Vec3d(-1.1), Vec3d(1.1),
                                         test::blobDensity);
        it = cache.emplace(voxel, test::loadThroughFile(grid, "blob" + std::to_string(voxel) + ".vdb")).first;
    }
    return it->second;
}

Image render(const LoadedVolume& v, RenderSettings s, Traversal t = Traversal::Hdda, int threads = 2) {
    s.render.traversal = t;
    RenderOptions o;
    o.threads = threads;
    return renderImage(s, *v.medium, o).image;
}

using test::relativeRmse;

TEST(ImageAgreement, HddaAndDenseDdaGiveTheSamePixels) {
    for (Interpolation interp : {Interpolation::Trilinear, Interpolation::Nearest})
    for (ShadowEstimator est : {ShadowEstimator::Exact, ShadowEstimator::Lattice}) {
        SCOPED_TRACE(std::string(toString(interp)) + ", " + toString(est) + " shadows");
        auto grid = test::sampleFunction(Transform::createLinearTransform(0.05), Vec3d(-1.1), Vec3d(1.1),
                                         test::blobDensity);
        const LoadedVolume v = test::loadThroughFile(grid, "blob-agree.vdb", interp);
        RenderSettings s = blobScene();
        s.render.interpolation = interp;
        s.render.shadow_estimator = est;
        s.render.spp = 2;
        const Image a = render(v, s, Traversal::Hdda), b = render(v, s, Traversal::Dda);
        ASSERT_EQ(a.values.size(), b.values.size());
        std::size_t identical = 0;
        double peak = 0;
        for (std::size_t i = 0; i < a.values.size(); ++i) {
            const double x = a.values[i], y = b.values[i];
            peak = std::max(peak, x);
            // Issue #2's tolerance; bit-identical is expected and counted below.
            ASSERT_LE(std::abs(x - y), 1e-5 * std::max(std::abs(x), std::abs(y)) + 1e-7) << "value " << i;
            identical += x == y;
        }
        EXPECT_GT(peak, 0.05);  // the image is not black
        EXPECT_EQ(identical, a.values.size()) << "HDDA and dense DDA differ in some bits";
    }
}

TEST(ImageAgreement, TheTreesHddaGivesTheBrickMapsPixels) {
    // A medium loaded under a memory budget too small for its brick map walks the tree's
    // HDDA instead (the path of media too large for a map): the same pixels.
    auto grid = test::sampleFunction(Transform::createLinearTransform(0.05), Vec3d(-1.1), Vec3d(1.1),
                                     test::blobDensity);
    const LoadedVolume mapped = test::loadThroughFile(grid, "blob-mapped.vdb");
    ASSERT_TRUE(test::sparseOf(mapped).usesBrickMap());
    const LoadedVolume tree = [&] {
        const test::ScopedBudget small("4K");
        return test::loadThroughFile(grid, "blob-tree.vdb");
    }();
    ASSERT_FALSE(test::sparseOf(tree).usesBrickMap());
    RenderSettings s = blobScene();
    for (ShadowEstimator est : {ShadowEstimator::Exact, ShadowEstimator::Lattice}) {
        s.render.shadow_estimator = est;
        const Image a = render(mapped, s), b = render(tree, s);
        ASSERT_EQ(a.values.size(), b.values.size());
        EXPECT_GT(*std::max_element(a.values.begin(), a.values.end()), 0.05f);  // the image is not black
        EXPECT_EQ(0, std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(float))) << toString(est);
    }
}

TEST(ImageAgreement, ThreadCountDoesNotChangeABit) {
    RenderSettings s = blobScene();
    s.render.spp = 3;
    for (ShadowEstimator est : {ShadowEstimator::Exact, ShadowEstimator::Lattice})
    for (Traversal t : {Traversal::Hdda, Traversal::Dda}) {
        s.render.shadow_estimator = est;
        const Image one = render(blob(0.05), s, t, 1), two = render(blob(0.05), s, t, 2);
        ASSERT_EQ(0, std::memcmp(one.values.data(), two.values.data(), one.values.size() * sizeof(float)));
    }
}

TEST(ImageAgreement, SeedChangesOnlyTheJitter) {
    RenderSettings s = blobScene();
    const Image a = render(blob(0.05), s);
    s.render.seed = 99;
    const Image b = render(blob(0.05), s);
    const double e = relativeRmse(b, a);
    EXPECT_GT(e, 0.0);   // a different jitter pattern...
    EXPECT_LT(e, 0.02);  // ...of the same picture (step noise is < 2 % RMS here)
}

TEST(ImageAgreement, HalfTheVoxelSizeGivesTheSameImage) {
    RenderSettings s = blobScene();
    s.render.spp = 4;
    const Image coarse = render(blob(0.05), s), fine = render(blob(0.025), s);
    const double e = relativeRmse(coarse, fine);
    std::printf("voxel 0.05 vs 0.025: relative RMSE %.4f\n", e);
    // Trilinear interpolation error of this smooth field at 0.05 plus step noise;
    // measured 0.30 %, required < 1 %.
    EXPECT_LT(e, 0.01);
}

TEST(ImageAgreement, RotatedNonUniformGridMatchesAxisAligned) {
    openvdb::Mat4d m = openvdb::Mat4d::identity();
    m.preScale(Vec3d(0.035, 0.05, 0.042));
    m.postRotate(openvdb::math::X_AXIS, 0.5);
    m.postRotate(openvdb::math::Y_AXIS, -0.8);
    m.postRotate(openvdb::math::Z_AXIS, 0.3);
    m.postTranslate(Vec3d(0.013, -0.021, 0.017));
    auto rotated = test::sampleFunction(Transform::createLinearTransform(m), Vec3d(-1.1), Vec3d(1.1), test::blobDensity);
    const LoadedVolume r = test::loadThroughFile(rotated, "blob-rotated.vdb");
    EXPECT_NEAR(r.medium->geometry().voxelSize, 0.035, 1e-12);
    RenderSettings s = blobScene();
    s.render.spp = 4;
    const double e = relativeRmse(render(r, s), render(blob(0.025), s));
    std::printf("rotated non-uniform vs axis-aligned: relative RMSE %.4f\n", e);
    // Measured 0.19 %, required < 1 % (interpolation error on a different lattice).
    EXPECT_LT(e, 0.01);
}

TEST(ImageAgreement, MirroredTransformRendersTheSameMedium) {
    openvdb::Mat4d m = openvdb::Mat4d::identity();
    m.preScale(Vec3d(-0.05, 0.05, 0.05));  // x mirrored
    auto mirrored = test::sampleFunction(Transform::createLinearTransform(m), Vec3d(-1.1), Vec3d(1.1), test::blobDensity);
    const LoadedVolume r = test::loadThroughFile(mirrored, "blob-mirrored.vdb");
    RenderSettings s = blobScene();
    s.render.spp = 4;
    const double e = relativeRmse(render(r, s), render(blob(0.05), s));
    EXPECT_LT(e, 0.02);
}

}  // namespace
}  // namespace vdbmarch
