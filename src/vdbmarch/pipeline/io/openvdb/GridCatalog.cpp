#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"

#include <fmt/format.h>

#include <map>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"

namespace vdbmarch {

std::string GridEntry::label() const {
    return sameNameCount > 1 ? fmt::format("{}[{}]", name, nameIndex) : name;
}

std::string GridEntry::describe() const {
    const std::string shown = name.empty() ? std::string("\"\"") : label();
    // Only floating-point values can be stored as half; the flag means nothing elsewhere.
    const bool half = halfStored && valueType.find("int") == std::string::npos && valueType != "bool";
    return fmt::format("{} ({}{}, {})", shown, valueType, half ? " as half" : "", gridClass);
}

std::string describeGrids(const std::vector<GridEntry>& grids) {
    if (grids.empty()) return "none";
    std::string out;
    for (const auto& g : grids) {
        if (!out.empty()) out += ", ";
        out += g.describe();
    }
    return out;
}

DefaultGrid chooseDefaultGrid(const std::vector<GridEntry>& grids, LevelSetMode levelSets,
                              const std::function<bool(std::size_t)>& isEmpty) {
    DefaultGrid out;
    if (const int density = findGrid(grids, "density"); density >= 0) {
        out.index = density;
        return out;
    }
    int firstEmpty = -1;
    for (std::size_t i = 0; i < grids.size(); ++i) {
        const GridEntry& g = grids[i];
        if (!g.isScalar()) continue;
        if (g.isLevelSet() && levelSets == LevelSetMode::Refuse) {
            out.sawLevelSet = true;
            continue;
        }
        if (g.gridClass != "fog volume" && g.gridClass != "unknown" && !g.isLevelSet()) continue;
        if (isEmpty(i)) {
            if (firstEmpty < 0) firstEmpty = static_cast<int>(i);
            continue;
        }
        out.index = static_cast<int>(i);
        return out;
    }
    out.index = firstEmpty;
    out.allEmpty = firstEmpty >= 0;
    return out;
}

void numberSameNames(std::vector<GridEntry>& grids) {
    std::map<std::string, int> seen;
    for (GridEntry& e : grids) e.nameIndex = seen[e.name]++;
    for (GridEntry& e : grids) e.sameNameCount = seen[e.name];
}

std::vector<GridEntry> catalogFromLayout(const VdbLayout& layout) {
    std::vector<GridEntry> out;
    for (const VdbGridLayout& g : layout.grids) {
        GridEntry e;
        e.name = g.metaName;
        e.valueType = valueTypeOfTree(g.treeType);
        e.gridClass = g.gridClass;
        e.halfStored = g.savedAsHalf;
        e.linearTransform = g.mapType != "NonlinearFrustumMap";
        out.push_back(e);
    }
    numberSameNames(out);
    return out;
}

std::string valueTypeOfTree(const std::string& treeType) {
    // Tree::treeType(): "Tree_" + the build type's name + "_" + each level's log2 size;
    // GridBase::valueType() names the value type.
    std::string t = treeType.rfind("Tree_", 0) == 0 ? treeType.substr(5) : treeType;
    while (!t.empty()) {
        const std::size_t cut = t.find_last_of('_');
        if (cut == std::string::npos || t.find_first_not_of("0123456789", cut + 1) != std::string::npos) break;
        t.resize(cut);
    }
    // A mask tree is named for its build type (ValueMask) but holds bool values.
    return t == "mask" ? "bool" : t;
}

LevelSetMode parseLevelSetMode(const std::string& text, const std::string& what) {
    if (text == "refuse") return LevelSetMode::Refuse;
    if (text == "fog") return LevelSetMode::Fog;
    throw usageError(fmt::format("{} '{}': expected refuse or fog", what, singleLine(text, 80)));
}

const char* toString(LevelSetMode mode) { return mode == LevelSetMode::Fog ? "fog" : "refuse"; }

int findGrid(const std::vector<GridEntry>& grids, const std::string& request) {
    std::string name = request;
    int index = 0;
    // `name[N]` selects among repeated names; a bare repeated name means name[0].
    const auto open = request.rfind('[');
    if (open != std::string::npos && request.size() > open + 2 && request.back() == ']') {
        const std::string digits = request.substr(open + 1, request.size() - open - 2);
        if (digits.find_first_not_of("0123456789") == std::string::npos && digits.size() < 9) {
            name = request.substr(0, open);
            index = std::stoi(digits);
        }
    }
    for (std::size_t i = 0; i < grids.size(); ++i)
        if (grids[i].name == name && grids[i].nameIndex == index) return static_cast<int>(i);
    // A grid literally named "a[1]" still wins over the index syntax.
    for (std::size_t i = 0; i < grids.size(); ++i)
        if (grids[i].name == request && grids[i].nameIndex == 0) return static_cast<int>(i);
    return -1;
}

std::string uniqueReadName(const GridEntry& grid) {
    if (grid.sameNameCount == 1) return grid.name;
    // OpenVDB's File::readGrid parses "name[N]" itself; passing the raw separator form
    // instead matches the wrong descriptor.
    return fmt::format("{}[{}]", grid.name, grid.nameIndex);
}

}  // namespace vdbmarch
