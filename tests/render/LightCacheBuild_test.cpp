// LightCache::build: every lattice point of every light computed exactly once, at the
// right place, in parallel, with the same cache for any thread count.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <atomic>
#include <cstring>
#include <mutex>
#include <set>
#include <thread>

#include "support/TestVolumes.h"
#include "vdbmarch/medium/SparseMedium.h"
#include "vdbmarch/render/LightCache.h"
#include "vdbmarch/render/Renderer.h"
#include "vdbmarch/render/SampleHash.h"

namespace vdbmarch {
namespace {

MediumGeometry lattice() {
    MediumGeometry g;
    g.activeLo = {-7, 3, 100};
    g.activeHi = {5, 40, 111};  // lattice 15 x 40 x 14, not a multiple of anything
    g.setSupport(Interpolation::Trilinear);
    return g;
}

/// A depth that depends only on (point, light, index) and says where it was computed.
double fakeDepth(const Vec3& p, std::size_t l, std::size_t n) {
    return double(mix64(std::uint64_t(n) * 131 + l) >> 40) + 1e-3 * (p.x + 2 * p.y + 3 * p.z);
}

struct Built {
    LightCache cache;
    std::set<std::thread::id> threads;
    std::size_t calls = 0;
};

void build(Built& b, int threads, std::size_t lights) {
    std::mutex m;
    std::atomic<std::size_t> calls{0};
    tbb::task_arena arena(threads);
    arena.execute([&] {
        b.cache.build(lattice(), lights, [&] {
            {
                std::lock_guard<std::mutex> lock(m);
                b.threads.insert(std::this_thread::get_id());
            }
            return [&](const Vec3& p, std::size_t l, std::size_t n) {
                ++calls;
                // A little work per point, so that a second worker has time to join.
                volatile double x = 0;
                for (int i = 0; i < 200; ++i) x = x + std::sqrt(double(i) + p.x * p.x);
                return fakeDepth(p, l, n);
            };
        });
    });
    b.calls = calls;
}

TEST(LightCacheBuild, EveryPointOfEveryLightAtItsPlace) {
    Built b;
    build(b, 2, 3);
    const MediumGeometry g = lattice();
    const auto lo = g.latticeLo(), dim = g.latticeDims();
    EXPECT_EQ(b.calls, std::size_t(dim[0] * dim[1] * dim[2]) * 3);
    for (std::size_t l = 0; l < 3; ++l)
        for (int i = 0; i < dim[0] - 1; ++i)
            for (int j = 0; j < dim[1] - 1; ++j)
                for (int k = 0; k < dim[2] - 1; ++k) {
                    const Vec3 p(double(lo[0] + i), double(lo[1] + j), double(lo[2] + k));
                    const std::size_t n = (std::size_t(i) * std::size_t(dim[1]) + std::size_t(j)) * std::size_t(dim[2]) +
                                          std::size_t(k);
                    // At a lattice point the interpolation returns the stored float.
                    ASSERT_EQ(b.cache.depth(l, p), double(float(fakeDepth(p, l, n)))) << l << " " << i << " " << j << " " << k;
                }
}

TEST(LightCacheBuild, SameCacheForAnyThreadCount) {
    Built one;
    build(one, 1, 2);
    EXPECT_EQ(one.threads.size(), 1u);
    const MediumGeometry g = lattice();
    const auto lo = g.latticeLo(), dim = g.latticeDims();
    for (int threads : {2, 3, 7}) {
        Built other;
        build(other, threads, 2);
        for (std::size_t l = 0; l < 2; ++l)
            for (double x = double(lo[0]); x < double(lo[0] + dim[0] - 1); x += 0.75)
                for (double y = double(lo[1]); y < double(lo[1] + dim[1] - 1); y += 1.3)
                    for (double z = double(lo[2]); z < double(lo[2] + dim[2] - 1); z += 0.9) {
                        const double a = one.cache.depth(l, Vec3(x, y, z)), b = other.cache.depth(l, Vec3(x, y, z));
                        ASSERT_EQ(0, std::memcmp(&a, &b, sizeof a)) << threads << " threads at " << x << "," << y << "," << z;
                    }
    }
}

TEST(LightCacheBuild, SamePixelsForOneThreeAndSevenThreads) {
    static const LoadedVolume v = [] {
        auto grid = test::sampleFunction(openvdb::math::Transform::createLinearTransform(0.08), openvdb::Vec3d(-1.1),
                                         openvdb::Vec3d(1.1), test::blobDensity);
        return test::loadThroughFile(grid, "blob-lightcache-build.vdb");
    }();
    Scene s;
    s.camera.width = 40;
    s.camera.height = 30;
    s.medium.sigma_s = Rgb(4.0);
    s.lights = {LightSpec{"directional", normalize(Vec3(0.3, 0.8, 0.52)), Rgb(3.0)},
                LightSpec{"directional", normalize(Vec3(-1, 0.1, 0.2)), Rgb(1.0)}};
    s.render.light_cache = true;
    std::vector<Image> images;
    for (int threads : {1, 3, 7}) {
        Scene copy = s;
        RenderOptions o;
        o.threads = threads;
        images.push_back(renderScene(copy, *v.medium, o).image);
    }
    for (std::size_t i = 1; i < images.size(); ++i)
        ASSERT_EQ(0, std::memcmp(images[0].rgba.data(), images[i].rgba.data(), images[0].rgba.size() * sizeof(float)));
}

}  // namespace
}  // namespace vdbmarch
