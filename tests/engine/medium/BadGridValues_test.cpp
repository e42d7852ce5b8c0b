/// @file BadGridValues_test.cpp
/// model.md §1 and §8: NaN, ±Inf and negative values of the emission and temperature
/// grids count as 0, and a colour component that is NaN/±Inf counts as 0 (others clamped
/// to [0, 1]), all before interpolation. Shown as values, not only as finite pixels: a
/// grid whose slab holds such values renders bit for bit as the same grid with 0 there
/// (and with 1 for a colour above 1), and differently from one with the slab left alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch {
namespace {

using openvdb::Coord;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN(), kInf = std::numeric_limits<float>::infinity();

/// What the slab x ∈ [4, 7] of a 16³ grid holds: the bad values, the zero they stand
/// for, or the grid's ordinary value.
enum class Slab { Bad, Zero, Plain };

openvdb::FloatGrid::Ptr scalarGrid(const std::string& name, float value, Slab slab) {
    auto g = test::makeBox(Coord(0), Coord(15), value, name);
    g->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    const float bad[] = {kNaN, kInf, -kInf, -3.0f};
    auto acc = g->getAccessor();
    int n = 0;
    for (int x = 4; x <= 7; ++x)
        for (int y = 0; y <= 15; ++y)
            for (int z = 0; z <= 15; ++z, ++n)
                if (slab != Slab::Plain) acc.setValue(Coord(x, y, z), slab == Slab::Bad ? bad[n % 4] : 0.0f);
    return g;
}

openvdb::Vec3SGrid::Ptr colourGrid(Slab slab) {
    auto g = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
    g->setName("Cd");
    g->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    auto acc = g->getAccessor();
    const openvdb::Vec3s bad[] = {{kNaN, 0.5f, 0.5f}, {0.5f, kInf, 0.5f}, {0.5f, 0.5f, -kInf}, {3.0f, 0.5f, 0.5f}};
    const openvdb::Vec3s good[] = {{0.0f, 0.5f, 0.5f}, {0.5f, 0.0f, 0.5f}, {0.5f, 0.5f, 0.0f}, {1.0f, 0.5f, 0.5f}};
    int n = 0;
    for (int x = 0; x <= 15; ++x)
        for (int y = 0; y <= 15; ++y)
            for (int z = 0; z <= 15; ++z, ++n) {
                const bool inSlab = x >= 4 && x <= 7 && slab != Slab::Plain;
                acc.setValue(Coord(x, y, z), !inSlab ? openvdb::Vec3s(0.8f, 0.6f, 0.4f)
                                                     : (slab == Slab::Bad ? bad[n % 4] : good[n % 4]));
            }
    return g;
}

Image renderWith(Slab emission, Slab temperature, Slab colour) {
    static int file = 0;
    const std::string path = test::writeVdb(
        "bad-values-" + std::to_string(file++) + ".vdb",
        {scalarGrid("density", 1.0f, Slab::Plain), scalarGrid("flame", 2.0f, emission),
         scalarGrid("temperature", 1.5f, temperature), colourGrid(colour)});
    const LoadedVolume v = loadVolume(path, "density", Interpolation::Trilinear, LevelSetMode::Refuse,
                                      ExtraGridNames{"flame", "temperature", "Cd"});
    RenderSettings s;
    s.camera.eye = Vec3(0.2, 1.1, 3.6);
    s.camera.lookat = Vec3(0.75, 0.75, 0.75);
    s.camera.width = 32;
    s.camera.height = 24;
    s.medium.sigma_s = Rgb(2.0);
    s.medium.sigma_a = Rgb(0.5);
    s.medium.emission_scale = 0.5;
    RenderOptions o;
    o.threads = 2;
    return renderImage(s, v.fields(), o).image;
}

bool identical(const Image& a, const Image& b) {
    return a.values.size() == b.values.size() &&
           std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(float)) == 0;
}

TEST(BadGridValues, EmissionAndTemperatureValuesThatAreNotFiniteOrNegativeReadAsZero) {
    const Image plain = renderWith(Slab::Plain, Slab::Plain, Slab::Plain);
    EXPECT_TRUE(identical(renderWith(Slab::Bad, Slab::Plain, Slab::Plain), renderWith(Slab::Zero, Slab::Plain, Slab::Plain)));
    EXPECT_FALSE(identical(renderWith(Slab::Zero, Slab::Plain, Slab::Plain), plain));  // the slab is seen
    EXPECT_TRUE(identical(renderWith(Slab::Plain, Slab::Bad, Slab::Plain), renderWith(Slab::Plain, Slab::Zero, Slab::Plain)));
    EXPECT_FALSE(identical(renderWith(Slab::Plain, Slab::Zero, Slab::Plain), plain));
}

TEST(BadGridValues, ColourComponentsThatAreNotFiniteReadAsZeroAndTheRestClamp) {
    const Image plain = renderWith(Slab::Plain, Slab::Plain, Slab::Plain);
    const Image zero = renderWith(Slab::Plain, Slab::Plain, Slab::Zero);
    EXPECT_TRUE(identical(renderWith(Slab::Plain, Slab::Plain, Slab::Bad), zero));
    EXPECT_FALSE(identical(zero, plain));
}

}  // namespace
}  // namespace vdbmarch
