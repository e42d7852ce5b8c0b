#include "vdbmarch/pipeline/io/openvdb/VdbFile.h"

#include <fmt/format.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>

#include <log4cplus/logger.h>
#include <nlohmann/json.hpp>
#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/IsolatedRead.h"
#include "vdbmarch/pipeline/io/openvdb/layout/LinearMap.h"

namespace vdbmarch {

void initOpenVdb() {
    static std::once_flag once;
    std::call_once(once, [] {
        openvdb::initialize();
        // OpenVDB logs warnings to stdout, which would corrupt `info --json`; every
        // problem we care about surfaces as an exception or a check of our own.
        log4cplus::Logger::getInstance(LOG4CPLUS_TEXT("openvdb")).setLogLevel(log4cplus::OFF_LOG_LEVEL);
    });
}

namespace {

/// Copies `n` bytes of `in` from `pos` to `out`, a MiB at a time.
void copyBytes(std::ifstream& in, std::uint64_t pos, std::uint64_t n, std::ofstream& out, const std::string& path) {
    std::vector<char> buf(1 << 20);
    in.seekg(std::streamoff(pos));
    while (n > 0 && in && out) {
        const std::size_t take = std::size_t(std::min<std::uint64_t>(n, buf.size()));
        in.read(buf.data(), std::streamsize(take));
        out.write(buf.data(), std::streamsize(take));
        n -= take;
    }
    if (!in || !out) throw inputError(fmt::format("{}: cannot copy its readable grids (read or write failed)", path));
}

/// A temporary copy of the file without the grids `drop` marks: the header, the new grid
/// count, then each kept grid's descriptor (its three positions moved with it) and stream.
std::string copyWithout(const std::string& path, const VdbLayout& layout, const std::vector<bool>& drop) {
    const char* tmp = std::getenv("TMPDIR");
    std::string name = std::string(tmp && *tmp ? tmp : "/tmp") + "/vdbmarch-registered-XXXXXX";
    const int fd = ::mkstemp(name.data());
    if (fd < 0) throw inputError(fmt::format("{}: cannot make a copy without its unregistered grids", path));
    ::close(fd);
    std::ifstream in(path, std::ios::binary);
    std::ofstream out(name, std::ios::binary | std::ios::trunc);
    copyBytes(in, 0, layout.gridCountPos, out, path);
    const auto kept = std::int32_t(std::count(drop.begin(), drop.end(), false));
    out.write(reinterpret_cast<const char*>(&kept), sizeof kept);
    for (std::size_t i = 0; i < layout.grids.size(); ++i) {
        if (drop[i]) continue;
        const VdbGridLayout& g = layout.grids[i];
        const std::int64_t shift = std::int64_t(out.tellp()) - std::int64_t(g.descriptorStart);
        const std::uint64_t names = g.streamStart - g.descriptorStart - 24;
        copyBytes(in, g.descriptorStart, names, out, path);
        std::int64_t positions[3];
        in.seekg(std::streamoff(g.descriptorStart + names));
        in.read(reinterpret_cast<char*>(positions), sizeof positions);
        for (auto& p : positions)
            if (p > 0) p += shift;
        out.write(reinterpret_cast<const char*>(positions), sizeof positions);
        copyBytes(in, g.streamStart, g.streamBytes, out, path);
    }
    out.close();
    if (!out) throw inputError(fmt::format("{}: cannot copy its readable grids (write failed)", path));
    return name;
}

}  // namespace

VdbFile openVdbFile(const std::string& path, VdbLayout layout) {
    initOpenVdb();
    VdbFile vdb;
    vdb.path = path;
    vdb.fullLayout = layout;
    vdb.unregistered.assign(layout.grids.size(), false);
    for (std::size_t i = 0; i < layout.grids.size(); ++i)
        vdb.unregistered[i] = !openvdb::GridBase::isRegistered(layout.grids[i].treeType);
    std::string openPath = path;
    if (layout.hasGridOffsets && std::count(vdb.unregistered.begin(), vdb.unregistered.end(), true) > 0) {
        openPath = copyWithout(path, layout, vdb.unregistered);
        VdbLayout kept = layout;
        kept.grids.clear();
        kept.gridNames.clear();
        for (std::size_t i = 0; i < layout.grids.size(); ++i)
            if (!vdb.unregistered[i]) {
                kept.grids.push_back(layout.grids[i]);
                kept.gridNames.push_back(layout.gridNames[i]);
            }
        layout = std::move(kept);
    } else {
        vdb.unregistered.assign(layout.grids.size(), false);
    }
    vdb.layout = std::move(layout);
    vdb.file = std::make_unique<openvdb::io::File>(openPath);
    try {
        // Delayed loading would keep the file mapped and defer errors into the render.
        vdb.file->open(/*delayLoad=*/false);
    } catch (const std::exception& e) {
        if (openPath != path) ::unlink(openPath.c_str());
        throw inputError(fmt::format("{}: not a readable VDB file ({})", path, singleLine(e.what())));
    }
    // The open stream keeps the copy's bytes; its name goes at once.
    if (openPath != path) ::unlink(openPath.c_str());
    return vdb;
}

openvdb::GridPtrVec readAllMetadata(VdbFile& vdb) {
    openvdb::GridPtrVecPtr sorted;
    try {
        sorted = vdb.file->readAllGridMetadata();
    } catch (const std::exception& e) {
        throw inputError(fmt::format("{}: corrupt grid metadata ({})", vdb.path, singleLine(e.what())));
    }
    const auto& order = vdb.layout.gridNames;
    if (order.size() != sorted->size()) return *sorted;  // order unknown
    // OpenVDB lists grids by name (same names in file order): restore the file's order.
    openvdb::GridPtrVec out;
    std::vector<bool> used(sorted->size(), false);
    for (const auto& name : order) {
        for (std::size_t i = 0; i < sorted->size(); ++i) {
            if (!used[i] && (*sorted)[i]->getName() == name) {
                used[i] = true;
                out.push_back((*sorted)[i]);
                break;
            }
        }
    }
    return out.size() == sorted->size() ? out : *sorted;
}

std::vector<GridEntry> catalogFromMetadata(const openvdb::GridPtrVec& grids) {
    std::vector<GridEntry> out;
    for (const auto& grid : grids) {
        GridEntry e;
        e.name = grid->getName();
        e.valueType = grid->valueType();
        e.gridClass = openvdb::GridBase::gridClassToString(grid->getGridClass());
        e.halfStored = grid->saveFloatAsHalf();
        e.linearTransform = grid->transform().isLinear();
        out.push_back(e);
    }
    numberSameNames(out);
    return out;
}

std::vector<GridEntry> readGridCatalog(const std::string& path) {
    const VdbLayout layout = readVdbLayout(path);
    return catalogFromJson(runIsolated(path, readLimitsFor(layout, 0), [&] {
        VdbFile vdb = openVdbFile(path, layout);
        return catalogToJson(catalogFromMetadata(readAllMetadata(vdb)));
    }));
}

std::string catalogToJson(const std::vector<GridEntry>& grids) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& g : grids)
        j.push_back({{"name", g.name}, {"index", g.nameIndex}, {"count", g.sameNameCount}, {"type", g.valueType},
                     {"class", g.gridClass}, {"half", g.halfStored}, {"linear", g.linearTransform}});
    // Names are bytes from the file, not necessarily UTF-8: CBOR keeps them as they are.
    const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(j);
    return std::string(cbor.begin(), cbor.end());
}

std::vector<GridEntry> catalogFromJson(const std::string& json) {
    std::vector<GridEntry> out;
    for (const auto& e : nlohmann::json::from_cbor(json)) {
        GridEntry g;
        g.name = e.at("name").get<std::string>();
        g.nameIndex = e.at("index").get<int>();
        g.sameNameCount = e.at("count").get<int>();
        g.valueType = e.at("type").get<std::string>();
        g.gridClass = e.at("class").get<std::string>();
        g.halfStored = e.at("half").get<bool>();
        g.linearTransform = e.at("linear").get<bool>();
        out.push_back(std::move(g));
    }
    return out;
}

void checkTransform(const std::string& path, const std::string& label, const openvdb::math::Transform& xf) {
    if (!xf.isLinear()) return;  // frustum maps are refused where it matters (the loader)
    const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    std::array<std::array<double, 4>, 4> rows{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) rows[r][c] = m(r, c);
    if (const std::string why = vdbfile::transformProblem(rows); !why.empty())
        throw inputError(fmt::format("{}: grid '{}' has an unusable transform: {}", path, label, why));
}

namespace {
struct RootCheck {
    std::string path, label;
    template <class GridT>
    void operator()(const GridT& grid) const {
        const auto& root = grid.tree().root();
        for (auto it = root.cbeginChildOn(); it; ++it)
            if (it.getCoord() != it->origin())
                throw inputError(fmt::format("{}: corrupt VDB file: grid '{}' has a root child stored at ({}, {}, {}) "
                                             "whose origin is ({}, {}, {})",
                                             path, label, it.getCoord().x(), it.getCoord().y(), it.getCoord().z(),
                                             it->origin().x(), it->origin().y(), it->origin().z()));
    }
};
}  // namespace

void checkTopology(const std::string& path, const std::string& label, const openvdb::GridBase& grid) {
    grid.apply<openvdb::GridTypes>(RootCheck{path, label});
}

}  // namespace vdbmarch
