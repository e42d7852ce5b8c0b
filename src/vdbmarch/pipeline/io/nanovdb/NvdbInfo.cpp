#include "vdbmarch/pipeline/io/nanovdb/NvdbInfo.h"

#include <cmath>

#include <fmt/format.h>
#include <nanovdb/NanoVDB.h>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {

namespace {

/// The root's stored range and mean of the active values, where the grid's flags say
/// NanoVDB computed them.
template <class BuildT>
std::optional<VdbValueStats> storedValues(const std::uint8_t* bytes, std::uint64_t voxels) {
    const auto* grid = reinterpret_cast<const nanovdb::NanoGrid<BuildT>*>(bytes);
    if (!grid->hasMinMax() || voxels == 0) return std::nullopt;
    const auto& root = grid->tree().root();
    VdbValueStats v;
    v.count = voxels;
    v.min = double(root.minimum());
    v.max = double(root.maximum());
    v.sum = grid->hasAverage() ? double(root.average()) * double(voxels) : 0.5 * (v.min + v.max) * double(voxels);
    if (!std::isfinite(v.min) || !std::isfinite(v.max) || !grid->hasAverage()) return std::nullopt;
    return v;
}

std::optional<VdbValueStats> valuesOf(const NvdbGrid& g) {
    const std::uint8_t* b = g.bytes.get();
    switch (nanovdb::GridType(g.info.gridType)) {
        case nanovdb::GridType::Float: return storedValues<float>(b, g.info.voxels);
        case nanovdb::GridType::Double: return storedValues<double>(b, g.info.voxels);
        case nanovdb::GridType::Fp4: return storedValues<nanovdb::Fp4>(b, g.info.voxels);
        case nanovdb::GridType::Fp8: return storedValues<nanovdb::Fp8>(b, g.info.voxels);
        case nanovdb::GridType::Fp16: return storedValues<nanovdb::Fp16>(b, g.info.voxels);
        case nanovdb::GridType::FpN: return storedValues<nanovdb::FpN>(b, g.info.voxels);
        default: return std::nullopt;
    }
}

}  // namespace

std::vector<GridEntry> catalogFromNvdb(const NvdbLayout& layout) {
    std::vector<GridEntry> out;
    for (const NvdbGridInfo& g : layout.grids) {
        GridEntry e;
        e.name = g.name;
        e.valueType = !g.scalar() ? g.type : g.type == "double" ? "double" : "float";
        e.gridClass = g.gridClass == "level set" || g.gridClass == "fog volume" || g.gridClass == "staggered"
                          ? g.gridClass : "unknown";
        out.push_back(std::move(e));
    }
    numberSameNames(out);
    return out;
}

std::vector<GridReport> reportsFromNvdb(const std::string& path, const NvdbLayout& layout) {
    const std::vector<GridEntry> catalog = catalogFromNvdb(layout);
    std::vector<GridReport> out;
    for (std::size_t i = 0; i < layout.grids.size(); ++i) {
        const NvdbGridInfo& info = layout.grids[i];
        GridReport r;
        r.entry = catalog[i];
        // info's "<transform> map": a NanoVDB map is affine; say how the values are stored.
        r.transform = fmt::format("NanoVDB {} {}, affine", info.type, info.codec == "none" ? "uncompressed" : info.codec);
        r.activeVoxels = info.voxels;
        for (int a = 0; a < 3; ++a) r.voxelSize[a] = info.voxelSize[a];
        if (!info.scalar()) {
            r.unreadable = fmt::format("a {} grid; vdbmarch renders float, double and quantised grids", info.type);
            out.push_back(r);
            continue;
        }
        NvdbGrid g;
        try {
            g = readNvdbGrid(path, layout, i);
        } catch (const Error& e) {
            r.unreadable = e.what();
            out.push_back(r);
            continue;
        }
        const nanovdb::Map& map = reinterpret_cast<const nanovdb::GridData*>(g.bytes.get())->mMap;
        const double* m = map.mMatD;
        r.voxelVolume = std::abs(m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                                 m[2] * (m[3] * m[7] - m[4] * m[6]));
        r.empty = info.voxels == 0;
        if (!r.empty) {
            for (int a = 0; a < 3; ++a) {
                r.indexMin[a] = info.indexLo[a];
                r.indexMax[a] = info.indexHi[a];
            }
            // The voxels' extent: the box around the images of the corners ±½.
            for (int c = 0; c < 8; ++c) {
                double p[3], w[3];
                for (int a = 0; a < 3; ++a) p[a] = (c >> a) & 1 ? r.indexMax[a] + 0.5 : r.indexMin[a] - 0.5;
                for (int a = 0; a < 3; ++a) w[a] = m[3 * a] * p[0] + m[3 * a + 1] * p[1] + m[3 * a + 2] * p[2] + map.mVecD[a];
                for (int a = 0; a < 3; ++a) {
                    r.worldMin[a] = c == 0 ? w[a] : std::min(r.worldMin[a], w[a]);
                    r.worldMax[a] = c == 0 ? w[a] : std::max(r.worldMax[a], w[a]);
                }
            }
            for (int a = 0; a < 3; ++a)
                if (!std::isfinite(r.worldMin[a]) || !std::isfinite(r.worldMax[a]))
                    throw inputError(fmt::format("{}: grid '{}' has a map that places its voxels at non-finite "
                                                 "positions", path, r.entry.label()));
            r.values = valuesOf(g);
        }
        out.push_back(r);
    }
    return out;
}

}  // namespace vdbmarch
