#pragma once
/// @file KernelChoice.h
/// The one place a frame's choices become the kernel's types: renderTilesWith<Sink> picks
/// the shadow estimator, the light cache, the grid terms and grey σt once, then runs the
/// tile loop with that RayMarcher. The kernels are compiled in the files of frame/kernels/
/// (the beauty's a file per field type, each other sink's a file for all three), so a
/// build compiles them in parallel.
#include "vdbmarch/engine/MarchParams.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {

class Camera;
class SparseLightCache;

/// What the tile loop needs of a frame besides the field, all of it fixed before the tiles.
struct TileFrame {
    const MarchParams& params;
    const Camera& camera;
    int spp = 1;
    const RenderOptions& options;
    const SparseLightCache* lightCache = nullptr;  ///< set: the plan built one
};

/// @brief Renders `frame` over `field` (SparseField, NanoField or DenseField) into `image`, with
/// SinkT (film/StepSinks.h) receiving each step.
template <class SinkT, class FieldT>
void renderTilesWith(const FieldT& field, const TileFrame& frame, Image& image, RenderStats& stats);

}  // namespace vdbmarch
