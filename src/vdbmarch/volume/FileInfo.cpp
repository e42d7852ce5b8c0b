#include "vdbmarch/volume/FileInfo.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/volume/VdbFile.h"

namespace vdbmarch {

std::vector<GridReport> inspectFile(const std::string& path) {
    VdbFile vdb = openVdbFile(path);
    const auto catalog = catalogFromMetadata(readAllMetadata(vdb));
    std::vector<GridReport> out;
    for (const auto& entry : catalog) {
        GridReport r;
        r.entry = entry;
        openvdb::GridBase::Ptr grid;
        try {
            grid = vdb.file->readGrid(uniqueReadName(entry));
        } catch (const std::exception& e) {
            throw inputError(fmt::format("{}: cannot read grid '{}' ({})", path, entry.label(), singleLine(e.what())));
        }
        const auto vs = grid->voxelSize();
        r.voxelSize = {vs.x(), vs.y(), vs.z()};
        r.transform = grid->transform().mapType();
        r.activeVoxels = grid->activeVoxelCount();
        const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
        r.empty = r.activeVoxels == 0 || box.empty();
        if (!r.empty) {
            const openvdb::BBoxd world =
                grid->transform().indexToWorld(openvdb::BBoxd(box.min().asVec3d() - 0.5, box.max().asVec3d() + 0.5));
            for (int i = 0; i < 3; ++i) {
                r.indexMin[i] = box.min()[i];
                r.indexMax[i] = box.max()[i];
                r.worldMin[i] = world.min()[i];
                r.worldMax[i] = world.max()[i];
            }
        }
        out.push_back(r);
    }
    return out;
}

std::string infoText(const std::string& path, const std::vector<GridReport>& grids) {
    std::string s = fmt::format("{}: {} grid{}\n", path, grids.size(), grids.size() == 1 ? "" : "s");
    for (const auto& g : grids) {
        s += fmt::format("  {}\n    voxel size ({:g}, {:g}, {:g}), {} map, {} active voxels\n", g.entry.describe(),
                         g.voxelSize[0], g.voxelSize[1], g.voxelSize[2], g.transform, g.activeVoxels);
        if (g.empty) {
            s += "    empty (no active voxels or tiles)\n";
        } else {
            s += fmt::format("    index bbox [{}, {}, {}] .. [{}, {}, {}]\n", g.indexMin[0], g.indexMin[1], g.indexMin[2],
                             g.indexMax[0], g.indexMax[1], g.indexMax[2]);
            s += fmt::format("    world bbox ({:g}, {:g}, {:g}) .. ({:g}, {:g}, {:g})\n", g.worldMin[0], g.worldMin[1],
                             g.worldMin[2], g.worldMax[0], g.worldMax[1], g.worldMax[2]);
        }
    }
    return s;
}

std::string infoJson(const std::string& path, const std::vector<GridReport>& grids) {
    nlohmann::json j;
    j["file"] = path;
    j["grids"] = nlohmann::json::array();
    for (const auto& g : grids) {
        nlohmann::json e;
        e["name"] = g.entry.name;
        e["label"] = g.entry.label();
        e["type"] = g.entry.valueType;
        e["class"] = g.entry.gridClass;
        e["half"] = g.entry.halfStored;
        e["transform"] = g.transform;
        e["voxel_size"] = g.voxelSize;
        e["active_voxels"] = g.activeVoxels;
        e["empty"] = g.empty;
        if (!g.empty) {
            e["index_bbox"] = {g.indexMin, g.indexMax};
            e["world_bbox"] = {g.worldMin, g.worldMax};
        }
        j["grids"].push_back(e);
    }
    return j.dump(2) + "\n";
}

}  // namespace vdbmarch
