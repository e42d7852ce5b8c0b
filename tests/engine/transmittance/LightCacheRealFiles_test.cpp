// The light cache on the real files of ../shared/data/vdb: within the bounds docs/model.md
// holds it to (relative RMSE <= 0.3 %, image mean within 0.1 %) against exact shadow rays.
// (Traversal and thread independence: LightCache_test.)
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <iterator>
#include <vector>
#include <filesystem>

#include "support/ImageCompare.h"
#include "support/TestVolumes.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"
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

RenderOutput render(const LoadedVolume& v, LightCacheMode mode) {
    RenderSettings s;
    s.camera.width = 96;
    s.camera.height = 54;
    s.render.light_cache = mode;
    RenderOptions o;
    o.threads = 2;
    return renderImage(s, *v.medium, o);
}

double meanRgb(const Image& im) {
    double sum = 0;
    for (std::size_t i = 0; i < im.values.size(); ++i)
        if (i % 4 != 3) sum += im.values[i];
    return sum;
}

/// The project's own sample (vdbmarch_make_sample), which the contract's rule names too.
std::string sampleCloud() {
    static const std::string path = [] {
        const std::string p = test::tempDir() + "/light-cache-sample.vdb";
        EXPECT_EQ(std::system(("'" VDBMARCH_MAKE_SAMPLE "' '" + p + "' >/dev/null 2>&1").c_str()), 0);
        return p;
    }();
    return path;
}

// docs/model.md: the cache may be on by default only within 0.3 % relative RMSE and
// 0.1 % in image mean of exact shadow rays on every shared file that renders and the
// sample; both `on` and the default `auto` are held to it, and the cache must have been
// built (bricks, exact shadow rays traced) for the comparison to mean anything.
TEST(LightCacheRealFiles, WithinTheBoundsOfExactShadowRays) {
    const std::string dir = VDBMARCH_SHARED_VDB_DIR;
    if (!std::filesystem::is_directory(dir)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found: " << dir;
    std::vector<RealFile> files(std::begin(kFiles), std::end(kFiles));
    std::vector<std::string> used;
    for (const RealFile& f : files) used.push_back(f.file);
    EXPECT_TRUE(test::accountsForEverySharedFile(used, test::sharedFilesWithoutFog()));
    int rendered = 0, autoUsedTheCache = 0;
    for (const RealFile& f : files) {
        const std::string path = dir + "/" + f.file;
        if (!std::filesystem::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data file not found: " << path;
        const LoadedVolume v = loadVolume(path, f.grid, Interpolation::Trilinear);
        const Image exact = render(v, LightCacheMode::Off).image;
        for (LightCacheMode mode : {LightCacheMode::On, LightCacheMode::Auto}) {
            const RenderOutput cached = render(v, mode);
            const SparseLightCache::Stats& st = cached.stats.lightCache;
            const double e = test::relativeRmse(cached.image, exact),
                         m = meanRgb(cached.image) / meanRgb(exact) - 1;
            std::printf("%s (%s): %llu bricks, %llu exact shadow rays; relative RMSE %.4f %%, mean %+.4f %%\n",
                        f.file, toString(mode), (unsigned long long)st.bricks, (unsigned long long)st.shadowRays,
                        100 * e, 100 * m);
            if (mode == LightCacheMode::On) {
                EXPECT_GT(st.bricks, 0u) << f.file << ": the cache was not built";
                EXPECT_GT(st.shadowRays, 0u) << f.file;
            } else if (st.bricks > 0) {
                ++autoUsedTheCache;
            }
            EXPECT_LE(e, 3e-3) << f.file << " " << toString(mode);
            EXPECT_LE(std::abs(m), 1e-3) << f.file << " " << toString(mode);
        }
        ++rendered;
    }
    // Every shared file of the list and the sample; auto builds the cache on some of them.
    EXPECT_EQ(rendered, int(files.size()));
    EXPECT_GE(rendered, 5);
    {
        const LoadedVolume v = loadVolume(sampleCloud(), "", Interpolation::Trilinear);
        const Image exact = render(v, LightCacheMode::Off).image;
        for (LightCacheMode mode : {LightCacheMode::On, LightCacheMode::Auto}) {
            const RenderOutput cached = render(v, mode);
            const double e = test::relativeRmse(cached.image, exact),
                         m = meanRgb(cached.image) / meanRgb(exact) - 1;
            std::printf("sample (%s): %llu bricks; relative RMSE %.4f %%, mean %+.4f %%\n", toString(mode),
                        (unsigned long long)cached.stats.lightCache.bricks, 100 * e, 100 * m);
            if (mode == LightCacheMode::On) {
                EXPECT_GT(cached.stats.lightCache.bricks, 0u);
            }
            if (mode == LightCacheMode::Auto && cached.stats.lightCache.bricks > 0) ++autoUsedTheCache;
            EXPECT_LE(e, 3e-3) << "sample " << toString(mode);
            EXPECT_LE(std::abs(m), 1e-3) << "sample " << toString(mode);
        }
    }
    EXPECT_GT(autoUsedTheCache, 0) << "auto never chose the cache: the default was not tested";
}

TEST(LightCacheRealFiles, NearFieldBricksGiveTheSamePixelsUnderBothTraversals) {
    // smoke1's sharp edges: bricks that only the near field lets pass at S = 1.
    const std::string path = std::string(VDBMARCH_SHARED_VDB_DIR) + "/openvdb_sample_smoke1_houdini_lib1.1.vdb";
    if (!std::filesystem::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data file not found: " << path;
    const LoadedVolume v = loadVolume(path, "", Interpolation::Trilinear);
    auto render = [&](Traversal t, int threads) {
        RenderSettings s;
        s.camera.width = 96;
        s.camera.height = 54;
        s.medium.sigma_s = Rgb(2.0);
        s.render.light_cache = LightCacheMode::On;
        s.render.traversal = t;
        RenderOptions o;
        o.threads = threads;
        return renderImage(s, *v.medium, o);
    };
    const RenderOutput h = render(Traversal::Hdda, 2), d = render(Traversal::Dda, 1);
    std::printf("bricks with the near field: %llu of %llu\n", (unsigned long long)h.stats.lightCache.nearField,
                (unsigned long long)h.stats.lightCache.bricks);
    EXPECT_GT(h.stats.lightCache.nearField, 0u);
    EXPECT_EQ(h.stats.lightCache.nearField, d.stats.lightCache.nearField);
    ASSERT_EQ(0, std::memcmp(h.image.values.data(), d.image.values.data(), h.image.values.size() * sizeof(float)));
}

}  // namespace
}  // namespace vdbmarch
