#pragma once
/// @file FieldSet.h
/// The fields one frame renders, by role: what the engine's entry point takes instead of
/// a scene or a file. The density, and model.md §8's emission, temperature and colour
/// grids, each a field over its own grid and transform, which medium/GridTerms.h turns
/// into the source and the tint at a point. The renderer reaches a field only through
/// its interface (DensityField.h: the field concept), never its tree.
namespace vdbmarch {

class DensityField;
class SparseField;
struct ColorField;

struct FieldSet {
    /// One density field is a field set (the single-grid renders of model.md §1).
    FieldSet(const DensityField& densityField) : density(&densityField) {}  // NOLINT: implicit on purpose
    /// No medium: an empty density grid (model.md §1 rev 3), whose frame is the background.
    FieldSet() = default;

    /// Null for an empty density grid: then the frame is the background, or with an
    /// emission the fire alone (model.md §8: the medium is the union of both supports).
    const DensityField* density = nullptr;
    const SparseField* emission = nullptr;     ///< may be `density` itself
    const SparseField* temperature = nullptr;  ///< needs `emission`
    const ColorField* color = nullptr;
};

}  // namespace vdbmarch
