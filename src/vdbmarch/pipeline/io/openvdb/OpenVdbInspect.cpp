#include "vdbmarch/pipeline/io/openvdb/OpenVdbInspect.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>
#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/IsolatedRead.h"
#include "vdbmarch/pipeline/io/openvdb/VdbFile.h"

namespace vdbmarch {

namespace {

/// Reads every grid of the file, one at a time (runs inside the isolated reader).
std::vector<GridReport> inspectGrids(const std::string& path, const VdbLayout& layout) {
    VdbFile vdb = openVdbFile(path, layout);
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
        checkTransform(path, entry.label(), grid->transform());
        checkTopology(path, entry.label(), *grid);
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
                if (!std::isfinite(r.worldMin[i]) || !std::isfinite(r.worldMax[i]))
                    throw inputError(fmt::format("{}: grid '{}' has a transform that places its voxels at non-finite "
                                                 "positions", path, entry.label()));
            }
        }
        out.push_back(r);
    }
    return out;
}

// The reports cross from the isolated reader as CBOR (names are raw bytes, not UTF-8).
std::string reportsToBytes(const std::vector<GridReport>& grids) {
    std::vector<GridEntry> entries;
    nlohmann::json j = nlohmann::json::array();
    for (const auto& g : grids) {
        entries.push_back(g.entry);
        j.push_back({{"vs", g.voxelSize}, {"n", g.activeVoxels}, {"empty", g.empty}, {"imin", g.indexMin},
                     {"imax", g.indexMax}, {"wmin", g.worldMin}, {"wmax", g.worldMax}, {"xf", g.transform}});
    }
    const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(nlohmann::json{{"catalog", catalogToJson(entries)},
                                                                                   {"grids", j}});
    return std::string(cbor.begin(), cbor.end());
}

std::vector<GridReport> reportsFromBytes(const std::string& bytes) {
    const nlohmann::json j = nlohmann::json::from_cbor(bytes);
    const auto entries = catalogFromJson(j.at("catalog").get<std::string>());
    std::vector<GridReport> out;
    const auto& grids = j.at("grids");
    for (std::size_t i = 0; i < grids.size() && i < entries.size(); ++i) {
        const auto& g = grids[i];
        GridReport r;
        r.entry = entries[i];
        r.voxelSize = g.at("vs").get<std::array<double, 3>>();
        r.activeVoxels = g.at("n").get<std::uint64_t>();
        r.empty = g.at("empty").get<bool>();
        r.indexMin = g.at("imin").get<std::array<int, 3>>();
        r.indexMax = g.at("imax").get<std::array<int, 3>>();
        r.worldMin = g.at("wmin").get<std::array<double, 3>>();
        r.worldMax = g.at("wmax").get<std::array<double, 3>>();
        r.transform = g.at("xf").get<std::string>();
        out.push_back(std::move(r));
    }
    return out;
}

}  // namespace

std::vector<GridReport> inspectWithOpenVdb(const std::string& path) {
    const VdbLayout layout = readVdbLayout(path);
    std::uint64_t bound = 0;  // grids are read one at a time
    for (std::size_t i = 0; i < layout.grids.size(); ++i) bound = std::max(bound, layout.gridMemoryBound(i));
    return reportsFromBytes(
        runIsolated(path, readLimitsFor(layout, bound), [&] { return reportsToBytes(inspectGrids(path, layout)); }));
}

}  // namespace vdbmarch
