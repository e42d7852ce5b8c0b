#pragma once
/// @file PipelineTestSupport.h
/// Helpers for the batch-pipeline tests: a short sequence of real .vdb frames whose
/// medium moves and grows, and EXRs read back raw (pixels in the file's own type, windows
/// and the scene header) for bit-for-bit comparisons.
#include <OpenImageIO/imageio.h>
#include "vdbmarch/core/openvdb/Grids.h"

#include <string>
#include <vector>

#include "cli/CliTestSupport.h"

namespace vdbmarch::test {

struct RawExr {
    bool ok = false;
    int x = 0, y = 0, width = 0, height = 0;          ///< data window
    int fullWidth = 0, fullHeight = 0;                 ///< display window
    OIIO::TypeDesc format;
    std::string scene;                                 ///< vdbmarch:scene
    std::vector<unsigned char> pixels;                 ///< as stored

    /// @brief The bytes of pixel row `j` (frame coordinates), columns [x0, x1).
    std::vector<unsigned char> row(int j, int x0, int x1) const {
        const std::size_t px = format.size() * 4;
        const auto* at = pixels.data() + (std::size_t(j - y) * width + std::size_t(x0 - x)) * px;
        return {at, at + std::size_t(x1 - x0) * px};
    }
};

inline RawExr readRawExr(const std::string& path) {
    RawExr r;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return r;
    const OIIO::ImageSpec& s = in->spec();
    r.x = s.x;
    r.y = s.y;
    r.width = s.width;
    r.height = s.height;
    r.fullWidth = s.full_width;
    r.fullHeight = s.full_height;
    r.format = s.format;
    r.scene = s.get_string_attribute("vdbmarch:scene");
    r.pixels.resize(s.image_bytes());
    r.ok = s.nchannels == 4 && in->read_image(0, 0, 0, 4, s.format, r.pixels.data());
    return r;
}

/// @brief `grid` alone in a .vdb file at `path`.
inline void writeGridFile(const std::string& path, const openvdb::GridBase::Ptr& grid) {
    openvdb::initialize();
    openvdb::io::File f(path);
    f.write({grid});
    f.close();
}

/// @brief A float grid named "density" with no active voxel: a frame before the smoke.
inline openvdb::FloatGrid::Ptr makeEmptyDensity() {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    return grid;
}

/// @brief Frame `frame` of a blob that moves +x and grows with the frame number, written
/// as `path` (a 0.1-voxel grid, a few thousand voxels: renders take milliseconds).
inline void writeMovingBlob(const std::string& path, int frame) {
    openvdb::initialize();
    const double shift = 0.15 * (frame % 100), scale = 1.0 + 0.1 * (frame % 100);
    auto grid = sampleFunction(openvdb::math::Transform::createLinearTransform(0.1),
                               openvdb::Vec3d(-1.1 * scale + shift, -1.1 * scale, -1.1 * scale),
                               openvdb::Vec3d(1.1 * scale + shift, 1.1 * scale, 1.1 * scale),
                               [&](const openvdb::Vec3d& p) {
                                   return blobDensity(openvdb::Vec3d((p.x() - shift) / scale, p.y() / scale,
                                                                     p.z() / scale));
                               });
    openvdb::io::File f(path);
    f.write({grid});
    f.close();
}

}  // namespace vdbmarch::test
