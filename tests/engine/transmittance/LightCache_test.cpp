// --light-cache (an option beyond model.md): close to exact shadow rays, deterministic,
// traversal-independent, and recorded in the scene so a header replays it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "support/ImageCompare.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/EngineError.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch {
namespace {

const LoadedVolume& blob() {
    static const LoadedVolume v = [] {
        auto grid = test::sampleFunction(openvdb::math::Transform::createLinearTransform(0.04), openvdb::Vec3d(-1.1),
                                         openvdb::Vec3d(1.1), test::blobDensity);
        return test::loadThroughFile(grid, "blob-lightcache.vdb");
    }();
    return v;
}

Scene scene(bool cache, Traversal t = Traversal::Hdda) {
    Scene s;
    s.camera.eye = Vec3(0.3, 0.2, 3.2);
    s.camera.lookat = Vec3(0, 0, 0);
    s.camera.width = 64;
    s.camera.height = 48;
    s.camera.fov = 50;
    s.medium.sigma_s = Rgb(4.0);
    s.medium.g = 0.3;
    s.lights = {DirectionalLightSpec{normalize(Vec3(0.3, 0.8, 0.52)), Rgb(3.0)},
                DirectionalLightSpec{normalize(Vec3(-1, 0.1, 0.2)), Rgb(1.0)}};
    s.render.spp = 4;
    s.render.light_cache = cache ? LightCacheMode::On : LightCacheMode::Off;
    s.render.traversal = t;
    return s;
}

Image render(Scene s, int threads = 2) {
    RenderOptions o;
    o.threads = threads;
    return renderImage(s, *blob().medium, o).image;
}

using test::relativeRmse;

TEST(LightCache, CloseToExactShadowRays) {
    const Image exact = render(scene(false)), cached = render(scene(true));
    const double e = relativeRmse(cached, exact);
    std::printf("light cache vs exact shadow rays: relative RMSE %.4f\n", e);
    EXPECT_GT(e, 0.0);   // it is an approximation...
    EXPECT_LT(e, 0.01);  // ...within 1 % here (measured 0.03 % over exact shadow depths, 0.14 % over lattice ones)
    // Transmittance (alpha) does not involve shadows: identical.
    for (std::size_t i = 3; i < exact.values.size(); i += 4) ASSERT_EQ(exact.values[i], cached.values[i]);
}

TEST(LightCache, SamePixelsForAnyThreadCountAndTraversal) {
    const Image a = render(scene(true, Traversal::Hdda), 1), b = render(scene(true, Traversal::Hdda), 2),
                c = render(scene(true, Traversal::Dda), 2);
    ASSERT_EQ(0, std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(float)));
    ASSERT_EQ(0, std::memcmp(a.values.data(), c.values.data(), a.values.size() * sizeof(float)));
}

TEST(LightCache, RecordedInTheSceneUnlessOff) {
    Scene s = scene(true);
    const std::string on = sceneToJson(s);
    EXPECT_NE(on.find("\"light_cache\": \"on\""), std::string::npos) << on;
    EXPECT_EQ(sceneFromJson(on, "", "t").render.light_cache, LightCacheMode::On);
    s.render.light_cache = LightCacheMode::Off;
    EXPECT_EQ(sceneToJson(s).find("light_cache"), std::string::npos);
    // Booleans from scenes written before the modes; anything else is refused.
    EXPECT_EQ(sceneFromJson(R"({"render": {"light_cache": true}})", "", "t").render.light_cache, LightCacheMode::On);
    EXPECT_EQ(sceneFromJson(R"({"render": {"light_cache": false}})", "", "t").render.light_cache, LightCacheMode::Off);
    EXPECT_EQ(sceneFromJson(R"({"render": {"light_cache": "auto"}})", "", "t").render.light_cache, LightCacheMode::Auto);
    EXPECT_THROW(sceneFromJson(R"({"render": {"light_cache": 1}})", "", "t"), Error);
    EXPECT_THROW(sceneFromJson(R"({"render": {"light_cache": "yes"}})", "", "t"), Error);
}

TEST(LightCache, AutoUsesItOnlyWhereItPaysOff) {
    // 8x6 pixels over the blob: a brick covers under a pixel, about 8 shadow rays, fewer
    // than the cache's coarsest level would trace (2 x 8). At 64x48 it pays off.
    Scene small = scene(false), large = scene(false);
    small.render.light_cache = large.render.light_cache = LightCacheMode::Auto;
    small.render.spp = large.render.spp = 1;
    small.camera.width = 8;
    small.camera.height = 6;
    RenderOptions o;
    EXPECT_EQ(renderImage(small, *blob().medium, o).stats.lightCache.bricks, 0u);
    EXPECT_GT(renderImage(large, *blob().medium, o).stats.lightCache.bricks, 0u);
    EXPECT_EQ(small.render.light_cache, LightCacheMode::Auto) << "kept, so a header replays the same choice";
}

TEST(LightCache, OnWithTheLatticeEstimatorIsAUsageError) {
    Scene s = scene(true);
    s.render.shadow_estimator = ShadowEstimator::Lattice;
    try {
        render(s);
        ADD_FAILURE() << "accepted";
    } catch (const EngineError& e) {
        EXPECT_EQ(e.exitCode(), 2);
        EXPECT_EQ(e.problem(), EngineProblem::LightCacheWithoutExact) << e.what();
    }
    s.render.light_cache = LightCacheMode::Auto;  // auto: exact shadow rays, no error
    EXPECT_NO_THROW(render(s));
}

}  // namespace
}  // namespace vdbmarch
