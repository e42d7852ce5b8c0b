#include "vdbmarch/pipeline/io/openvdb/OpenVdbInspect.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include <nlohmann/json.hpp>
#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/IsolatedRead.h"
#include "vdbmarch/pipeline/io/openvdb/VdbFile.h"

namespace vdbmarch {

namespace {

/// The active values of a float or double grid, tiles counting their voxels.
std::optional<VdbValueStats> activeValues(const openvdb::GridBase& grid) {
    VdbValueStats v;
    auto add = [&](const auto& typed) {
        for (auto it = typed.cbeginValueOn(); it; ++it) v.add(double(*it), it.getVoxelCount());
    };
    if (const auto* f = dynamic_cast<const openvdb::FloatGrid*>(&grid)) add(*f);
    else if (const auto* d = dynamic_cast<const openvdb::DoubleGrid*>(&grid)) add(*d);
    else return std::nullopt;
    return v;
}

/// Reads every grid of the file, one at a time (runs inside the isolated reader). A grid
/// OpenVDB cannot read (a type it does not register, a damaged point attribute) is
/// reported as unreadable and the others still are.
std::vector<GridReport> inspectGrids(const std::string& path, const VdbLayout& layout) {
    VdbFile vdb = openVdbFile(path, layout);
    const std::vector<GridEntry> opened = catalogFromMetadata(readAllMetadata(vdb));
    const std::vector<GridEntry> listed = catalogFromLayout(vdb.fullLayout);
    std::vector<GridReport> out;
    std::size_t next = 0;  // the next grid of the opened file
    for (std::size_t i = 0; i < vdb.unregistered.size() || next < opened.size(); ++i) {
        GridReport r;
        if (i < vdb.unregistered.size() && vdb.unregistered[i]) {
            r.entry = listed[i];
            r.unreadable = fmt::format("grid type {} is not one OpenVDB {} registers",
                                       singleLine(vdb.fullLayout.grids[i].treeType, 64), OPENVDB_LIBRARY_VERSION_STRING);
            out.push_back(r);
            continue;
        }
        if (next >= opened.size()) break;
        const GridEntry& entry = opened[next++];
        r.entry = entry;
        openvdb::GridBase::Ptr grid;
        try {
            grid = vdb.file->readGrid(uniqueReadName(entry));
        } catch (const std::exception& e) {
            r.unreadable = singleLine(e.what());
            out.push_back(r);
            continue;
        }
        checkTransform(path, entry.label(), grid->transform());
        checkTopology(path, entry.label(), *grid);
        const auto vs = grid->voxelSize();
        r.voxelSize = {vs.x(), vs.y(), vs.z()};
        r.transform = grid->transform().mapType();
        r.voxelVolume = grid->transform().voxelVolume();
        r.values = activeValues(*grid);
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
        nlohmann::json e = {{"vs", g.voxelSize}, {"n", g.activeVoxels}, {"empty", g.empty}, {"imin", g.indexMin},
                            {"imax", g.indexMax}, {"wmin", g.worldMin}, {"wmax", g.worldMax}, {"xf", g.transform},
                            {"vv", g.voxelVolume}, {"bad", g.unreadable}};
        if (const auto& v = g.values) e["vals"] = {v->count, v->nonFinite, v->min, v->max, v->sum};
        j.push_back(e);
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
        r.voxelVolume = g.at("vv").get<double>();
        r.unreadable = g.at("bad").get<std::string>();
        if (g.contains("vals")) {
            const auto& v = g.at("vals");
            r.values = VdbValueStats{v.at(0).get<std::uint64_t>(), v.at(1).get<std::uint64_t>(), v.at(2).get<double>(),
                                     v.at(3).get<double>(), v.at(4).get<double>()};
        }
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
