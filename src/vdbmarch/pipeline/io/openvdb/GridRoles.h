#pragma once
/// @file GridRoles.h
/// What a grid's name and type say it holds, by the names Houdini (density, temperature,
/// flame, heat, Cd, vel), Blender (density, temperature, flame, heat, color_r/g/b,
/// velocity), EmberGen (smoke, temperature, flames, fuel) and OpenVDB's tools write: for
/// `info`, and for the one line a render prints when it leaves a file's fire unused.
#include <string>
#include <vector>

#include "vdbmarch/pipeline/io/GridRole.h"
#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"

namespace vdbmarch {

/// @brief The role the grid's name and value type suggest (None when they say nothing).
GridRole likelyRole(const GridEntry& grid);

/// @brief "density", "emission", "temperature", "colour", "velocity" ("" for None).
const char* roleName(GridRole role);

/// @brief The flags that would use the file's emission, temperature and colour grids
/// (the first of each by name; a colour as a vec3 grid or Blender's color_r,g,b), or ""
/// when it has none: e.g. "--emission-grid flame --temperature-grid temperature". Grids
/// whose `empty[i]` is true are passed over (`empty` may be shorter: unknown is not
/// empty); a temperature alone is offered as its own emission (fire where it is hot).
std::string fireFlags(const std::vector<GridEntry>& grids, const std::vector<bool>& empty = {});

}  // namespace vdbmarch
