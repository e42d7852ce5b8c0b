#pragma once
/// @file LinearMap.h
/// A grid's linear transform as the pre-read keeps it (VdbGridLayout::mapType and
/// mapFields), evaluated the way OpenVDB's math maps evaluate it (math/Maps.h): what
/// `info` and the grid catalog report without OpenVDB. No OpenVDB header is included.
#include <array>
#include <string>

namespace vdbmarch::vdbfile {

using Vec3d = std::array<double, 3>;

class LinearMap {
public:
    /// @brief Whether the pre-read keeps `mapType`'s fields (every map OpenVDB registers
    /// but the frustum).
    static bool keeps(const std::string& mapType);

    LinearMap(const std::string& mapType, const std::array<double, 18>& fields);

    /// @brief MapBase::applyMap: index space to world space.
    Vec3d apply(const Vec3d& index) const;
    /// @brief MapBase::voxelSize(): the stored voxel size, or the lengths of the images of
    /// the unit vectors for an affine map.
    Vec3d voxelSize() const;
    /// @brief The affine matrix (row vectors; translation in row 3), getAffineMap()'s.
    std::array<std::array<double, 4>, 4> matrix() const;
    /// @brief Whether OpenVDB's AffineMap refuses this matrix as nearly singular when it
    /// reads it (maps that hold an AffineMap only).
    bool openVdbRefuses() const;

private:
    enum class Kind { Affine, Scale, ScaleTranslate, Translation } mKind;
    std::array<double, 18> mF;
};

/// @brief The determinant of the matrix's linear part: one voxel's signed world volume.
double determinant3(const std::array<std::array<double, 4>, 4>& m);

/// @brief Why a transform cannot place voxels (a matrix entry not finite or above 1e15, a
/// voxel size under 1e-15, a (nearly) singular matrix), or "" when it can.
std::string transformProblem(const std::array<std::array<double, 4>, 4>& m);

}  // namespace vdbmarch::vdbfile
