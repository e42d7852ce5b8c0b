// The light cache on the real files of ../shared/data/vdb: within the bounds docs/model.md
// holds it to (relative RMSE <= 0.3 %, image mean within 0.1 %) against exact shadow rays.
// (Traversal and thread independence: LightCache_test.)
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "support/ImageCompare.h"
#include "vdbmarch/medium/SparseMedium.h"
#include "vdbmarch/render/Renderer.h"
#include "vdbmarch/volume/VolumeLoader.h"
#include "support/SharedData.h"

namespace vdbmarch {
namespace {

struct RealFile {
    const char* file;
    const char* grid;
};

const RealFile kFiles[] = {
    {"blender_mantaflow_smoke_lib8_24grids_0001.vdb", ""},
    {"houdini15_fog_sphere_filever223.vdb", ""},
    {"houdini20.5_three_grids_same_name_density.vdb", "density[2]"},
    {"openvdb7_double_precision_dense_smoke.vdb", ""},
    {"openvdb_sample_smoke1_houdini_lib1.1.vdb", ""},
};

Image render(const LoadedVolume& v, LightCacheMode mode) {
    Scene s;
    s.camera.width = 96;
    s.camera.height = 54;
    s.render.light_cache = mode;
    RenderOptions o;
    o.threads = 2;
    return renderScene(s, *v.medium, o).image;
}

double meanRgb(const Image& im) {
    double sum = 0;
    for (std::size_t i = 0; i < im.rgba.size(); ++i)
        if (i % 4 != 3) sum += im.rgba[i];
    return sum;
}

TEST(LightCacheRealFiles, WithinTheBoundsOfExactShadowRays) {
    const std::string dir = VDBMARCH_SHARED_VDB_DIR;
    if (!std::filesystem::is_directory(dir)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found: " << dir;
    for (const RealFile& f : kFiles) {
        const std::string path = dir + "/" + f.file;
        if (!std::filesystem::exists(path)) continue;
        const LoadedVolume v = loadVolume(path, f.grid, Interpolation::Trilinear);
        const Image exact = render(v, LightCacheMode::Off), cached = render(v, LightCacheMode::On);
        const double e = test::relativeRmse(cached, exact), m = meanRgb(cached) / meanRgb(exact) - 1;
        std::printf("%s: relative RMSE %.4f %%, mean %+.4f %%\n", f.file, 100 * e, 100 * m);
        EXPECT_LE(e, 3e-3) << f.file;
        EXPECT_LE(std::abs(m), 1e-3) << f.file;
    }
}

TEST(LightCacheRealFiles, NearFieldBricksGiveTheSamePixelsUnderBothTraversals) {
    // smoke1's sharp edges: bricks that only the near field lets pass at S = 1.
    const std::string path = std::string(VDBMARCH_SHARED_VDB_DIR) + "/openvdb_sample_smoke1_houdini_lib1.1.vdb";
    if (!std::filesystem::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data file not found: " << path;
    const LoadedVolume v = loadVolume(path, "", Interpolation::Trilinear);
    auto render = [&](Traversal t, int threads) {
        Scene s;
        s.camera.width = 96;
        s.camera.height = 54;
        s.medium.sigma_s = Rgb(2.0);
        s.render.light_cache = LightCacheMode::On;
        s.render.traversal = t;
        RenderOptions o;
        o.threads = threads;
        return renderScene(s, *v.medium, o);
    };
    const RenderOutput h = render(Traversal::Hdda, 2), d = render(Traversal::Dda, 1);
    std::printf("bricks with the near field: %llu of %llu\n", (unsigned long long)h.stats.lightCache.nearField,
                (unsigned long long)h.stats.lightCache.bricks);
    EXPECT_GT(h.stats.lightCache.nearField, 0u);
    EXPECT_EQ(h.stats.lightCache.nearField, d.stats.lightCache.nearField);
    ASSERT_EQ(0, std::memcmp(h.image.rgba.data(), d.image.rgba.data(), h.image.rgba.size() * sizeof(float)));
}

}  // namespace
}  // namespace vdbmarch
