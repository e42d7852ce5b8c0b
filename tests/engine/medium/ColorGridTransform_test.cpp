/// @file ColorGridTransform_test.cpp
/// model.md §8: a colour grid is read through its own transform, wherever its voxels lie
/// against the density's. The colour is (1, 0, 0) where world x < 0.75 and (0, 0, 1)
/// beyond, on a lattice of another voxel size (0.05) and origin than the density's
/// (0.1). The colour tints σs, so a point scatters only the channels its colour holds:
/// left of the boundary a pixel has red and no blue, right of it blue and no red. A
/// renderer that read the colour through the density's index space would put the
/// boundary at x ≈ 1.5 (the index scaled by the voxel ratio): every pixel red.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/frame/Renderer.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch {
namespace {

using openvdb::Vec3d;
using openvdb::math::Transform;

constexpr double kBoundary = 0.75;  // world x where the colour turns from red to blue

LoadedVolume tintedBox() {
    auto density = test::makeBox(openvdb::Coord(0), openvdb::Coord(15), 1.0f);  // world [-0.05, 1.55]³
    density->setTransform(Transform::createLinearTransform(0.1));
    auto xf = Transform::createLinearTransform(0.05);
    xf->postTranslate(Vec3d(0.013, -0.021, 0.017));
    auto colour = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
    colour->setName("Cd");
    colour->setTransform(xf);
    auto acc = colour->getAccessor();
    const openvdb::CoordBBox box(xf->worldToIndexCellCentered(Vec3d(-0.3)), xf->worldToIndexCellCentered(Vec3d(1.9)));
    for (auto it = box.begin(); it; ++it)
        acc.setValue(*it, xf->indexToWorld(*it).x() < kBoundary ? openvdb::Vec3s(1, 0, 0) : openvdb::Vec3s(0, 0, 1));
    const std::string path = test::writeVdb("colour-own-transform.vdb", {density, colour});
    return loadVolume(path, "density", Interpolation::Nearest, LevelSetMode::Refuse, ExtraGridNames{"", "", "Cd"});
}

TEST(ColorGridTransform, TheColourIsReadWhereItsOwnTransformPutsIt) {
    const LoadedVolume v = tintedBox();
    ASSERT_TRUE(v.medium && v.color);
    RenderSettings s;
    // Far away and narrow: rays nearly parallel to −z, so a column of pixels is a world x.
    const double distance = 30;
    s.camera.eye = Vec3(0.75, 0.75, 0.75 + distance);
    s.camera.lookat = Vec3(0.75, 0.75, 0.75);
    s.camera.fov = 4;
    s.camera.width = 48;
    s.camera.height = 8;
    s.medium.sigma_s = Rgb(2.0);
    s.medium.sigma_a = Rgb(0.0);
    s.lights = {DirectionalLightSpec{normalize(Vec3(0.2, 0.3, 0.93)), Rgb(3.0)}};
    s.background = Rgb(0.0);
    s.render.interpolation = Interpolation::Nearest;
    RenderOptions o;
    o.threads = 2;
    const Image img = renderImage(s, v.fields(), o).image;

    // World x of column i where its centre ray crosses the box's front (z = 1.55) and back
    // (z = −0.05) faces; a column counts when both lie two colour voxels from the boundary
    // and inside the box.
    const double halfWidth = std::tan(s.camera.fov * M_PI / 360);  // fov is horizontal
    int left = 0, right = 0;
    for (int i = 0; i < s.camera.width; ++i) {
        const double u = (2 * (i + 0.5) / s.camera.width - 1) * halfWidth;
        const double front = 0.75 + u * (distance - 0.8), back = 0.75 + u * (distance + 0.8);
        const double lo = std::min(front, back), hi = std::max(front, back);
        if (lo < 0.05 || hi > 1.45) continue;
        const float* p = img.pixel(i, s.camera.height / 2);
        if (hi < kBoundary - 0.1) {
            ++left;
            EXPECT_GT(p[0], 0.01f) << "column " << i << " at x " << lo;
            EXPECT_EQ(p[2], 0.0f) << "column " << i << " at x " << lo << ": blue left of the boundary";
        } else if (lo > kBoundary + 0.1) {
            ++right;
            EXPECT_EQ(p[0], 0.0f) << "column " << i << " at x " << lo << ": red right of the boundary";
            EXPECT_GT(p[2], 0.01f) << "column " << i << " at x " << lo;
        }
        EXPECT_EQ(p[1], 0.0f) << "column " << i << ": no colour holds green";
    }
    EXPECT_GE(left, 8);
    EXPECT_GE(right, 8);
}

}  // namespace
}  // namespace vdbmarch
