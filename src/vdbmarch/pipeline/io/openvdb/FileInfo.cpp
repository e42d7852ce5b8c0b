#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"

#include "vdbmarch/pipeline/io/openvdb/GridRoles.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/OpticalDepth.h"
#include "vdbmarch/pipeline/io/openvdb/layout/LinearMap.h"

namespace vdbmarch {

namespace {

using vdbfile::LinearMap;

/// Whether the pre-read saw all that OpenVDB would report of grid `g` (VdbLayout.h).
bool layoutDescribes(const VdbGridLayout& g) {
    return g.treeChecked && !g.instance && g.plainMetadata && g.metaName == g.name && LinearMap::keeps(g.mapType) &&
           !LinearMap(g.mapType, g.mapFields).openVdbRefuses();
}

/// Transform::indexToWorld(BBoxd): the box around the images of the eight corners.
void worldBox(const LinearMap& map, const GridReport& r, std::array<double, 3>& lo, std::array<double, 3>& hi) {
    for (int c = 0; c < 8; ++c) {
        vdbfile::Vec3d p;
        for (int a = 0; a < 3; ++a) p[a] = ((c >> a) & 1 ? r.indexMax[a] + 0.5 : r.indexMin[a] - 0.5);
        const vdbfile::Vec3d w = map.apply(p);
        for (int a = 0; a < 3; ++a) {
            lo[a] = c == 0 ? w[a] : std::min(lo[a], w[a]);
            hi[a] = c == 0 ? w[a] : std::max(hi[a], w[a]);
        }
    }
}

/// The grid a render picks without --grid (scene.md `grid`, level sets refused), or -1.
int defaultGrid(const std::vector<GridReport>& grids) {
    std::vector<GridEntry> entries;
    for (const auto& g : grids) entries.push_back(g.entry);
    const int i = chooseDefaultGrid(entries, LevelSetMode::Refuse, [&](std::size_t k) {
                      return grids[k].empty || !grids[k].unreadable.empty();
                  }).index;
    return i >= 0 && grids[std::size_t(i)].unreadable.empty() ? i : -1;
}

/// τ across a grid at `medium`: for a fog grid that is not named like emission,
/// temperature or colour (whose values are no density), with values.
std::optional<OpticalDepthAcross> depthOf(const GridReport& g, const InfoMedium& medium) {
    if (!g.values || g.empty || g.entry.isLevelSet() || !g.unreadable.empty()) return std::nullopt;
    if (const GridRole role = likelyRole(g.entry); role != GridRole::None && role != GridRole::Density)
        return std::nullopt;
    return opticalDepthAcross(medium.sigmaT, medium.densityScale, g.values->mean(), g.activeVoxels, g.voxelVolume);
}

std::string valuesText(const VdbValueStats& v) {
    std::string s = v.count ? fmt::format("    values {:g} .. {:g}, mean {:g} (active)", v.min, v.max, v.mean())
                            : std::string("    values: none finite");
    if (v.nonFinite) s += fmt::format("; {} NaN or infinite, read as 0", v.nonFinite);
    return s + "\n";
}

}  // namespace

std::optional<std::vector<GridReport>> reportsFromLayout(const std::string& path, const VdbLayout& layout) {
    if (!std::all_of(layout.grids.begin(), layout.grids.end(), layoutDescribes)) return std::nullopt;
    const std::vector<GridEntry> catalog = catalogFromLayout(layout);
    std::vector<GridReport> out;
    for (std::size_t i = 0; i < layout.grids.size(); ++i) {
        const VdbGridLayout& g = layout.grids[i];
        const LinearMap map(g.mapType, g.mapFields);
        GridReport r;
        r.entry = catalog[i];
        if (const std::string why = vdbfile::transformProblem(map.matrix()); !why.empty())
            throw inputError(fmt::format("{}: grid '{}' has an unusable transform: {}", path, r.entry.label(), why));
        r.voxelSize = map.voxelSize();
        r.voxelVolume = vdbfile::determinant3(map.matrix());
        r.transform = g.mapType;
        if (g.valuesDecoded) r.values = g.values;
        r.activeVoxels = g.activeVoxels;
        r.empty = g.activeVoxels == 0;
        if (!r.empty) {
            for (int a = 0; a < 3; ++a) {
                r.indexMin[a] = g.activeMin[a];
                r.indexMax[a] = g.activeMax[a];
            }
            worldBox(map, r, r.worldMin, r.worldMax);
            for (int a = 0; a < 3; ++a)
                if (!std::isfinite(r.worldMin[a]) || !std::isfinite(r.worldMax[a]))
                    throw inputError(fmt::format("{}: grid '{}' has a transform that places its voxels at non-finite "
                                                 "positions", path, r.entry.label()));
        }
        out.push_back(r);
    }
    return out;
}

std::string infoText(const std::string& path, const std::vector<GridReport>& grids, const InfoMedium& medium) {
    std::string s = fmt::format("{}: {} grid{}\n", path, grids.size(), grids.size() == 1 ? "" : "s");
    const int chosen = defaultGrid(grids);
    for (std::size_t i = 0; i < grids.size(); ++i) {
        const GridReport& g = grids[i];
        const GridRole role = likelyRole(g.entry);
        s += fmt::format("  {}{}{}\n    voxel size ({:g}, {:g}, {:g}), {} map, {} active voxels\n", g.entry.describe(),
                         role == GridRole::None ? "" : fmt::format(", looks like {}", roleName(role)),
                         int(i) == chosen ? ", rendered by default" : "", g.voxelSize[0], g.voxelSize[1], g.voxelSize[2], g.transform, g.activeVoxels);
        if (!g.unreadable.empty()) {
            s += fmt::format("    unreadable: {}\n", g.unreadable);
            continue;
        }
        if (g.empty) {
            s += "    empty (no active voxels or tiles)\n";
        } else {
            s += fmt::format("    index bbox [{}, {}, {}] .. [{}, {}, {}]\n", g.indexMin[0], g.indexMin[1], g.indexMin[2],
                             g.indexMax[0], g.indexMax[1], g.indexMax[2]);
            s += fmt::format("    world bbox ({:g}, {:g}, {:g}) .. ({:g}, {:g}, {:g})\n", g.worldMin[0], g.worldMin[1],
                             g.worldMin[2], g.worldMax[0], g.worldMax[1], g.worldMax[2]);
            if (g.values) s += valuesText(*g.values);
            if (const auto d = depthOf(g, medium)) {
                s += fmt::format("    optical depth ~ {:.3g} across ({:.3g} world units at sigma_t {:g} x density "
                                 "scale {:g})\n", d->tau, d->across, medium.sigmaT, medium.densityScale);
                if (const std::string advice = densityScaleAdvice(medium.densityScale, *d);
                    int(i) == chosen && !advice.empty())
                    s += fmt::format("    {}\n", advice);
            }
        }
    }
    std::vector<GridEntry> entries;
    std::vector<bool> empty;
    for (const auto& g : grids) {
        entries.push_back(g.entry);
        empty.push_back(g.empty);
    }
    if (const std::string flags = fireFlags(entries, empty); !flags.empty())
        s += fmt::format("  fire and colour: render with {}\n", flags);
    return s;
}

std::string infoJson(const std::string& path, const std::vector<GridReport>& grids, const InfoMedium& medium) {
    nlohmann::json j;
    j["file"] = path;
    j["grids"] = nlohmann::json::array();
    const int chosen = defaultGrid(grids);
    for (std::size_t i = 0; i < grids.size(); ++i) {
        const GridReport& g = grids[i];
        nlohmann::json e;
        e["default"] = int(i) == chosen;
        e["name"] = g.entry.name;
        e["label"] = g.entry.label();
        e["type"] = g.entry.valueType;
        e["class"] = g.entry.gridClass;
        e["half"] = g.entry.halfStored;
        e["transform"] = g.transform;
        e["voxel_size"] = g.voxelSize;
        e["active_voxels"] = g.activeVoxels;
        e["empty"] = g.empty;
        if (const GridRole role = likelyRole(g.entry); role != GridRole::None) e["role"] = roleName(role);
        if (!g.unreadable.empty()) e["unreadable"] = g.unreadable;
        if (!g.empty && g.unreadable.empty()) {
            e["index_bbox"] = {g.indexMin, g.indexMax};
            e["world_bbox"] = {g.worldMin, g.worldMax};
        }
        if (g.values && g.unreadable.empty()) {
            nlohmann::json v = {{"non_finite", g.values->nonFinite}};
            if (g.values->count) {
                v["min"] = g.values->min;
                v["max"] = g.values->max;
                v["mean"] = g.values->mean();
            }
            e["values"] = v;
        }
        if (const auto d = depthOf(g, medium))
            e["optical_depth"] = {{"tau", d->tau}, {"across", d->across}, {"sigma_t", medium.sigmaT},
                                  {"density_scale", medium.densityScale}};
        j["grids"].push_back(e);
    }
    return j.dump(2) + "\n";
}

}  // namespace vdbmarch
