#include "vdbmarch/pipeline/io/openvdb/GridCatalog.h"

#include <fmt/format.h>

#include <map>

#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/IsolatedRead.h"
#include "vdbmarch/pipeline/io/openvdb/VdbFile.h"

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

std::vector<GridEntry> catalogFromMetadata(const openvdb::GridPtrVec& grids) {
    std::vector<GridEntry> out;
    std::map<std::string, int> seen;
    for (const auto& grid : grids) {
        GridEntry e;
        e.name = grid->getName();
        e.nameIndex = seen[e.name]++;
        e.valueType = grid->valueType();
        e.gridClass = openvdb::GridBase::gridClassToString(grid->getGridClass());
        e.halfStored = grid->saveFloatAsHalf();
        e.linearTransform = grid->transform().isLinear();
        out.push_back(e);
    }
    for (auto& e : out) e.sameNameCount = seen[e.name];
    return out;
}

std::vector<GridEntry> readGridCatalog(const std::string& path) {
    const VdbLayout layout = readVdbLayout(path);
    return catalogFromJson(runIsolated(path, readLimitsFor(layout, 0), [&] {
        VdbFile vdb = openVdbFile(path, layout);
        return catalogToJson(catalogFromMetadata(readAllMetadata(vdb)));
    }));
}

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
