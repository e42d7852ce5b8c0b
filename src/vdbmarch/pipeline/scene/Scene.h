#pragma once
/// @file Scene.h
/// The scene description of scene.md: the engine's RenderSettings plus what only the
/// pipeline knows (the file, its frames, the grid's name), every field with its default.
#include <string>

#include "vdbmarch/engine/RenderSettings.h"
#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

namespace vdbmarch {

struct Scene : RenderSettings {
    std::string vdb;   ///< path of the .vdb, or a frame pattern (FramePattern); absolute once resolved
    /// The frames of a sequence (FrameList syntax), empty for a still; a frame's own
    /// resolved scene has none: its `vdb` names that frame's file.
    std::string frames;
    std::string grid;  ///< empty = the default choice of scene.md
    LevelSetMode levelset = LevelSetMode::Refuse;  ///< medium.levelset: how a level-set grid is read
    /// model.md §8's grids by role (medium.emission_grid, ...: io/GridRole.h), picked like
    /// `grid`; their constants are in `medium`.
    ExtraGridNames roleGrids;
};

}  // namespace vdbmarch
