#pragma once
/// @file GridCatalog.h
/// What a .vdb file holds, read from its grid descriptors and metadata only, and the
/// choice of the grid to render (scene.md's `grid` row).
#include <functional>
#include <string>
#include <vector>

namespace vdbmarch {

/// @brief One grid of a file, as its header describes it (no voxel data read).
struct GridEntry {
    std::string name;        ///< the grid's name ("" for unnamed grids)
    int nameIndex = 0;       ///< N of `name[N]`: its rank among same-named grids, file order
    int sameNameCount = 1;   ///< how many grids share this name
    std::string valueType;   ///< OpenVDB value type: float, double, vec3s, int32, ...
    std::string gridClass;   ///< fog volume, level set, staggered, unknown
    bool halfStored = false; ///< float values saved as 16-bit half
    bool linearTransform = true;

    bool isScalar() const { return valueType == "float" || valueType == "double"; }
    bool isLevelSet() const { return gridClass == "level set"; }
    /// @brief `name`, or `name[N]` when the name repeats in the file.
    std::string label() const;
    /// @brief "name (type, class)" for error messages.
    std::string describe() const;
};

/// What a level-set grid is to a render (scene.md medium.levelset): refused, or read as
/// fog, converted on load by OpenVDB's sdfToFogVolume (model.md §8).
enum class LevelSetMode { Refuse, Fog };

/// @brief "refuse" or "fog", else a usage error naming `what`.
LevelSetMode parseLevelSetMode(const std::string& text, const std::string& what);
const char* toString(LevelSetMode mode);

struct VdbLayout;

/// @brief The grids of a file from its pre-read alone (no OpenVDB), in file order: what
/// catalogFromMetadata (VdbFile.h) gives when each grid's "name" metadata is the name
/// its descriptor stores (VdbGridLayout::metaName == name), as OpenVDB writes them.
std::vector<GridEntry> catalogFromLayout(const VdbLayout& layout);

/// @brief GridBase::valueType() of a grid of tree type `treeType`: "float" for
/// "Tree_float_5_4_3", "bool" for a mask tree.
std::string valueTypeOfTree(const std::string& treeType);

/// @brief Sets each grid's nameIndex and sameNameCount from the names, in file order.
void numberSameNames(std::vector<GridEntry>& grids);

/// @brief "a (float, fog volume), b (vec3s, unknown)" — for one-line error messages.
std::string describeGrids(const std::vector<GridEntry>& grids);

/// @brief scene.md's default grid: 'density', else the first non-empty fog (or unknown
/// class) scalar grid, level sets counting as fog only under LevelSetMode::Fog, else the
/// first empty one (`allEmpty`: it renders as the background); -1 when there is none
/// (`sawLevelSet`: only refused level sets). `isEmpty(i)` is asked in file order, only
/// of candidates, so a caller may read the tree to answer (metadata can lie).
struct DefaultGrid {
    int index = -1;
    bool allEmpty = false;
    bool sawLevelSet = false;
};
DefaultGrid chooseDefaultGrid(const std::vector<GridEntry>& grids, LevelSetMode levelSets,
                              const std::function<bool(std::size_t)>& isEmpty);

/// @brief Index of the grid that `request` names (`name` or `name[N]`) or -1.
int findGrid(const std::vector<GridEntry>& grids, const std::string& request);

/// @brief The name File::readGrid takes for exactly this grid (`name[N]` when repeated).
std::string uniqueReadName(const GridEntry& grid);

}  // namespace vdbmarch
