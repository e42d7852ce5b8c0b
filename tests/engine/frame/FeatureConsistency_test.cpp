/// @file FeatureConsistency_test.cpp
/// The features added since the traversal and thread tests were written — point lights
/// (inside the medium and beside it), emission with a blackbody colour, a colour grid in
/// its own transform, layers and deep output — under the same consistency guarantees:
/// the HDDA and the dense DDA give the same bits, and so do 1, 2, 3 and 7 threads, for the
/// beauty, every layer and every deep sample. Consistency only (the physics of each
/// feature is checked against closed forms elsewhere), but in-process and small, so the
/// sanitizer build runs every one of these code paths too (issue #24 item 4).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/FeatureFrames.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch {
namespace {

using openvdb::Vec3d;
using openvdb::math::Transform;

/// A blob of smoke (voxel 0.05), fire in its lower half (its own grid, voxel 0.04,
/// reaching below the smoke), a temperature over the fire's transform and a colour grid
/// (voxel 0.07, shifted) that tints the smoke red on the left and blue on the right.
const LoadedVolume& pyro() {
    static const LoadedVolume v = [] {
        auto density = test::sampleFunction(Transform::createLinearTransform(0.05), Vec3d(-1.1), Vec3d(1.1),
                                            test::blobDensity);
        density->setName("density");
        const openvdb::GridPtrVec fire = test::featureFire();
        auto colourXf = Transform::createLinearTransform(0.07);
        colourXf->postTranslate(Vec3d(0.013, -0.02, 0.031));
        openvdb::Vec3SGrid::Ptr colour = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
        colour->setTransform(colourXf);
        colour->setName("Cd");
        colour->setGridClass(openvdb::GRID_UNKNOWN);
        auto acc = colour->getAccessor();
        const openvdb::CoordBBox box(colourXf->worldToIndexCellCentered(Vec3d(-1.2)),
                                     colourXf->worldToIndexCellCentered(Vec3d(1.2)));
        for (auto it = box.begin(); it; ++it) {
            const Vec3d p = colourXf->indexToWorld(*it);
            acc.setValue(*it, p.x() < 0 ? openvdb::Vec3s(1.0f, 0.3f, 0.2f) : openvdb::Vec3s(0.2f, 0.4f, 1.0f));
        }
        const std::string path = test::writeVdb("feature-pyro.vdb", {density, fire[0], fire[1], colour});
        return loadVolume(path, "density", Interpolation::Trilinear, LevelSetMode::Refuse,
                          ExtraGridNames{"flame", "temperature", "Cd"});
    }();
    return v;
}

using test::Frame;
using test::sameBits;

/// The pyro's frame with every layer and deep samples (test::Sink::LayersDeep).
Frame renderFrame(RenderSettings s, Traversal t, int threads, ShadowEstimator est) {
    s.render.traversal = t;
    s.render.shadow_estimator = est;
    return test::renderFrame(pyro().fields(), s, test::Sink::LayersDeep, threads);
}

TEST(FeatureConsistency, TheLoadedPyroHasEveryTerm) {
    const LoadedVolume& v = pyro();
    ASSERT_TRUE(v.medium);
    EXPECT_TRUE(v.emission);
    EXPECT_TRUE(v.temperature);
    EXPECT_TRUE(v.color);
}

TEST(FeatureConsistency, HddaAndDenseDdaGiveTheSameBitsWithEveryFeature) {
    for (const bool inside : {true, false})
        for (const ShadowEstimator est : {ShadowEstimator::Exact, ShadowEstimator::Lattice}) {
            SCOPED_TRACE(std::string(inside ? "point light inside" : "point light outside") + ", " + toString(est));
            const RenderSettings s = test::featureScene(inside);
            const Frame hdda = renderFrame(s, Traversal::Hdda, 2, est), dda = renderFrame(s, Traversal::Dda, 2, est);
            EXPECT_GT(hdda.peak, 0.05);  // the image is not black
            EXPECT_GT(hdda.samples.size(), hdda.counts.size());  // deep pixels hold several samples
            EXPECT_TRUE(sameBits(hdda, dda));
        }
}

TEST(FeatureConsistency, OneTwoThreeAndSevenThreadsGiveTheSameBits) {
    const RenderSettings s = test::featureScene(true);
    for (const Traversal t : {Traversal::Hdda, Traversal::Dda}) {
        const Frame one = renderFrame(s, t, 1, ShadowEstimator::Exact);
        for (const int threads : {2, 3, 7})
            EXPECT_TRUE(sameBits(one, renderFrame(s, t, threads, ShadowEstimator::Exact)))
                << threads << " threads, " << toString(t);
    }
}

}  // namespace
}  // namespace vdbmarch
