#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <map>

#include <cstring>
#include <type_traits>
#include <istream>
#include <ostream>
#include <streambuf>

#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tree/LeafManager.h>

#include "vdbmarch/core/ClosestName.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/field/FieldSet.h"
#include "vdbmarch/engine/field/openvdb/ColorField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbDensity.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbGrids.h"
#include "vdbmarch/pipeline/io/openvdb/GridCopy.h"
#include "vdbmarch/pipeline/io/openvdb/GridFields.h"
#include "vdbmarch/pipeline/io/openvdb/GridRoles.h"
#include "vdbmarch/pipeline/io/openvdb/MemoryStreams.h"
#include "vdbmarch/pipeline/io/openvdb/IsolatedRead.h"
#include "vdbmarch/pipeline/io/openvdb/VdbFile.h"

namespace vdbmarch {

namespace {

using openvdb::FloatGrid;
using openvdb::FloatTree;


/// " (did you mean 'densty'?)" for a request close to one of the file's labels, else "".
std::string didYouMean(const std::vector<GridEntry>& grids, const std::string& request) {
    std::vector<std::string> labels;
    for (const GridEntry& g : grids) labels.push_back(g.label());
    const std::string close = closeName(request, labels);
    return close.empty() ? "" : fmt::format(" (did you mean '{}'?)", close);
}

/// A usable grid: the default choice may skip what a named request must refuse.
std::string unusableReason(const GridEntry& g, LevelSetMode levelSets) {
    if (!g.isScalar()) return fmt::format("is {}, not a scalar float or double grid", g.valueType);
    if (g.isLevelSet() && levelSets == LevelSetMode::Refuse)
        return "is a level set (a signed distance field), not a fog volume: render it as fog with --levelset fog "
               "(scene: medium.levelset)";
    if (!g.linearTransform) return "has a non-linear (frustum) transform, which vdbmarch does not support";
    return {};
}

/// The default grid of scene.md; when it had to read a grid to see it is non-empty, that
/// grid comes back in `read` so it is not read twice.
/// Where the grids come from: a file's catalogue and a reader of its grid i (a .vdb's or a
/// .nvdb's, NvdbGrids.h), inside the isolated reader.
struct GridSource {
    std::vector<GridEntry> grids;
    std::function<openvdb::GridBase::Ptr(std::size_t)> read;
    /// Set: whether the parent reads grid i itself as the density (NvdbDensity.h), so the
    /// reply carries an empty grid in its place.
    std::function<bool(std::size_t)> readByParent = nullptr;
};

int chooseDefault(const std::string& path, const GridSource& source, LevelSetMode levelSets,
                  openvdb::GridBase::Ptr& read) {
    const std::vector<GridEntry>& grids = source.grids;
    const DefaultGrid choice = chooseDefaultGrid(grids, levelSets, [&](std::size_t i) {
        // Emptiness needs the tree: metadata such as file_bbox can lie.
        auto grid = source.read(i);
        if (grid->activeVoxelCount() == 0) return true;
        read = grid;
        return false;
    });
    if (choice.index >= 0) return choice.index;  // every fog grid empty: the first one, rendered as the background
    if (grids.empty()) throw inputError(fmt::format("{}: the file holds no grids", path));
    if (choice.sawLevelSet)
        throw inputError(fmt::format("{}: no fog volume to render, only level set grids (render them as fog with "
                                     "--levelset fog, scene: medium.levelset); grids: {}", path, describeGrids(grids)));
    throw inputError(fmt::format("{}: no scalar grid (float or double fog volume) to render; grids: {}", path,
                                 describeGrids(grids)));
}

/// The part of loading that parses the file (inside the isolated reader): the catalog,
/// the grid choice, and the chosen grid as read, handed back as
/// [u64 catalog size][catalog][i32 index][OpenVDB stream of the grid, uncompressed].
/// model.md §8: a level set read as fog, converted by OpenVDB (0 outside, a linear ramp
/// over the interior half of the narrow band, 1 inside).
struct ToFog {
    template <class GridT>
    void operator()(GridT& grid) const {
        if constexpr (std::is_floating_point_v<typename GridT::ValueType>)
            openvdb::tools::sdfToFogVolume(grid);
    }
};

/// The grids a render reads, in the reply's order: the density, then each role of
/// io/GridRoles.h, a role of channels taking three slots (a vec3 grid in all three).
enum Slot { kDensity, kEmission, kTemperature, kColorR, kColorG, kColorB, kSlots };

/// Whether the density of `slots` is read by the parent: `byParent` says so of its grid
/// and no role shares it.
bool densityReadByParent(const std::array<std::int32_t, kSlots>& slots, const std::function<bool(std::size_t)>& byParent) {
    const std::int32_t i = slots[kDensity];
    return byParent && i >= 0 && std::count(slots.begin(), slots.end(), i) == 1 && byParent(std::size_t(i));
}

/// @brief The first slot of a role.
constexpr int slotOf(GridRole role) {
    int slot = 1;
    for (const GridRoleSpec& r : kGridRoles) {
        if (r.role == role) break;
        slot += r.channels ? 3 : 1;
    }
    return slot;
}
static_assert(slotOf(GridRole::Emission) == kEmission && slotOf(GridRole::Temperature) == kTemperature &&
                  slotOf(GridRole::Color) == kColorR && kColorR + 3 == kSlots,
              "the slots follow io/GridRoles.h");

const char* slotField(int slot) {
    if (slot == kDensity) return "density grid";
    for (const GridRoleSpec& r : kGridRoles)
        if (slot >= slotOf(r.role) && slot < slotOf(r.role) + (r.channels ? 3 : 1)) return r.what;
    return "grid";
}

bool isVec3(const GridEntry& g) { return g.valueType == "vec3s" || g.valueType == "vec3d"; }

/// The grid a role names, checked for what the role needs.
int pickRole(const std::string& path, const std::vector<GridEntry>& grids, const std::string& request, int slot,
             bool vector, LevelSetMode levelSets) {
    const int index = findGrid(grids, request);
    if (index < 0)
        throw inputError(fmt::format("{}: no grid named '{}' for the {}{}; grids: {}", path, request, slotField(slot),
                                     didYouMean(grids, request), describeGrids(grids)));
    const GridEntry& g = grids[std::size_t(index)];
    std::string why;
    if (vector) {
        if (!isVec3(g))
            why = fmt::format("is {}, not a vec3 grid (three scalar grids are named as R,G,B)", g.valueType);
        else if (!g.linearTransform)
            why = "has a non-linear (frustum) transform, which vdbmarch does not support";
    } else {
        why = unusableReason(g, levelSets);
    }
    if (!why.empty())
        throw inputError(fmt::format("{}: {} '{}' {}; grids: {}", path, slotField(slot), g.label(), why,
                                     describeGrids(grids)));
    return index;
}

/// A role's grid names: one grid, or for a role of channels one vec3 grid or three
/// scalar grids "R,G,B".
std::vector<std::string> roleNames(const GridRoleSpec& role, const std::string& request) {
    if (!role.channels) return {request};
    std::vector<std::string> names;
    std::size_t from = 0;
    for (;;) {
        const std::size_t comma = request.find(',', from);
        names.push_back(request.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
        if (comma == std::string::npos) break;
        from = comma + 1;
    }
    return names;
}

/// The slots' grid indices (−1: none) for the density `density` and the `extra` requests.
std::array<std::int32_t, kSlots> pickRoles(const std::string& path, const std::vector<GridEntry>& grids, int density,
                                           const ExtraGridNames& extra, LevelSetMode levelSets) {
    std::array<std::int32_t, kSlots> slots;
    slots.fill(-1);
    slots[kDensity] = density;
    for (const GridRoleSpec& role : kGridRoles) {
        const std::string& request = extra[role.role];
        if (request.empty()) continue;
        const int first = slotOf(role.role);
        const std::vector<std::string> names = roleNames(role, request);
        if (role.channels && names.size() != 1 && names.size() != 3)
            throw usageError(fmt::format("the {} '{}' names {} grids: one vec3 grid or three scalar grids R,G,B",
                                         role.what, request, names.size()));
        if (role.channels && names.size() == 1) {
            slots[std::size_t(first)] = slots[std::size_t(first + 1)] = slots[std::size_t(first + 2)] =
                pickRole(path, grids, names[0], first, true, levelSets);
        } else {
            for (std::size_t c = 0; c < names.size(); ++c)
                slots[std::size_t(first) + c] = pickRole(path, grids, names[c], first + int(c), false, levelSets);
        }
    }
    return slots;
}

std::string readChosenGrids(const std::string& path, const GridSource& source, const std::string& gridRequest,
                            LevelSetMode levelSets, const ExtraGridNames& extra) {
    try {
        const std::vector<GridEntry>& grids = source.grids;
        int index;
        openvdb::GridBase::Ptr base;
        if (gridRequest.empty()) {
            index = chooseDefault(path, source, levelSets, base);
        } else {
            index = findGrid(grids, gridRequest);
            if (index < 0)
                throw inputError(fmt::format("{}: no grid named '{}'{}; grids: {}", path, gridRequest,
                                             didYouMean(grids, gridRequest), describeGrids(grids)));
        }
        const GridEntry& entry = grids[index];
        if (const std::string why = unusableReason(entry, levelSets); !why.empty())
            throw inputError(fmt::format("{}: grid '{}' {}; grids: {}", path, entry.label(), why, describeGrids(grids)));
        const std::array<std::int32_t, kSlots> slots = pickRoles(path, grids, index, extra, levelSets);

        // Each grid once, in slot order: a role naming a grid read before shares it.
        openvdb::GridCPtrVec read;
        std::vector<std::int32_t> readIndex;
        for (int slot = 0; slot < kSlots; ++slot) {
            const std::int32_t i = slots[std::size_t(slot)];
            if (i < 0 || std::find(readIndex.begin(), readIndex.end(), i) != readIndex.end()) continue;
            const GridEntry& g = grids[std::size_t(i)];
            if (slot == kDensity && densityReadByParent(slots, source.readByParent)) {
                read.push_back(openvdb::FloatGrid::create(0.0f));
                readIndex.push_back(i);
                continue;
            }
            openvdb::GridBase::Ptr grid = slot == kDensity && base ? base : source.read(std::size_t(i));
            checkTransform(path, g.label(), grid->transform());
            checkTopology(path, g.label(), *grid);
            if (g.isLevelSet()) grid->apply<openvdb::TypeList<openvdb::FloatGrid, openvdb::DoubleGrid>>(ToFog{});
            grid->setSaveFloatAsHalf(false);  // values are floats now: no conversion either way
            read.push_back(grid);
            readIndex.push_back(i);
        }

        std::string out;
        const std::string catalog = catalogToJson(grids);
        const std::uint64_t n = catalog.size();
        out.append(reinterpret_cast<const char*>(&n), sizeof n).append(catalog);
        out.append(reinterpret_cast<const char*>(slots.data()), sizeof slots);
        StringSink sink(out);
        std::ostream os(&sink);
        openvdb::io::Stream stream(os);
        stream.setCompression(openvdb::io::COMPRESS_NONE);
        stream.write(read);
        os.flush();
        return out;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw inputError(fmt::format("{}: cannot read grid data ({}); the file may be truncated or corrupt", path,
                                     singleLine(e.what())));
    }
}

std::string readChosenGrid(const std::string& path, const VdbLayout& layout, const std::string& gridRequest,
                           LevelSetMode levelSets, const ExtraGridNames& extra) {
    VdbFile vdb = openVdbFile(path, layout);
    GridSource source;
    try {
        source.grids = catalogFromMetadata(readAllMetadata(vdb));
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw inputError(fmt::format("{}: cannot read grid data ({}); the file may be truncated or corrupt", path,
                                     singleLine(e.what())));
    }
    source.read = [&](std::size_t i) { return vdb.file->readGrid(uniqueReadName(source.grids[i])); };
    return readChosenGrids(path, source, gridRequest, levelSets, extra);
}

/// The same over a .nvdb (model.md §11): each grid checked and decoded by NvdbGrids.h, but
/// with `densityHere` a density the parent reads natively (NvdbDensity.h).
std::string readChosenNvdb(const std::string& path, const NvdbLayout& layout, const std::string& gridRequest,
                           LevelSetMode levelSets, const ExtraGridNames& extra, bool densityHere) {
    GridSource source{catalogFromNvdb(layout), [&](std::size_t i) { return readNvdbAsOpenVdb(path, layout, i); }};
    if (densityHere) source.readByParent = [&](std::size_t i) { return readsNatively(layout.grids[i]); };
    return readChosenGrids(path, source, gridRequest, levelSets, extra);
}

/// The child's reply: the catalogue (JSON), the slots' grid indices, then the grids as an
/// OpenVDB stream, each once in slot order. Our own child wrote it; a malformed one is a
/// bug, reported as such. `bySlot` gets each slot's grid (null where none).
void decodeReply(const std::string& reply, std::vector<GridEntry>& grids, std::array<std::int32_t, kSlots>& slots,
                 std::array<openvdb::GridBase::Ptr, kSlots>& bySlot) {
    std::uint64_t n = 0;
    if (reply.size() < sizeof n) throw std::runtime_error("short reply");
    std::memcpy(&n, reply.data(), sizeof n);
    if (n > reply.size() - sizeof n - sizeof slots) throw std::runtime_error("short reply");
    grids = catalogFromJson(reply.substr(sizeof n, n));
    std::memcpy(slots.data(), reply.data() + sizeof n + n, sizeof slots);
    for (const std::int32_t i : slots)
        if (i < -1 || i >= std::int32_t(grids.size())) throw std::runtime_error("bad grid index");
    if (slots[kDensity] < 0) throw std::runtime_error("no density grid index");
    const std::size_t at = sizeof n + n + sizeof slots;
    MemorySource src(reply.data() + at, reply.size() - at);
    std::istream is(&src);
    openvdb::io::Stream stream(is, /*delayLoad=*/false);
    const openvdb::GridPtrVecPtr read = stream.getGrids();
    if (!read) throw std::runtime_error("no grid in the reply");
    std::vector<std::int32_t> readIndex;
    for (int slot = 0; slot < kSlots; ++slot) {
        const std::int32_t i = slots[std::size_t(slot)];
        if (i < 0) continue;
        auto it = std::find(readIndex.begin(), readIndex.end(), i);
        if (it == readIndex.end()) {
            if (readIndex.size() >= read->size()) throw std::runtime_error("missing grids in the reply");
            readIndex.push_back(i);
            it = readIndex.end() - 1;
        }
        bySlot[std::size_t(slot)] = (*read)[std::size_t(it - readIndex.begin())];
    }
    if (readIndex.size() != read->size()) throw std::runtime_error("extra grids in the reply");
}

}  // namespace

namespace {

/// The pre-read's bound of the memory the child needs: the largest grid (the default
/// choice may read several, one after another) plus every extra grid named.
std::uint64_t readBound(const VdbLayout& layout, const ExtraGridNames& extra) {
    std::uint64_t bound = 0, extras = 0;
    for (std::size_t i = 0; i < layout.grids.size(); ++i) bound = std::max(bound, layout.gridMemoryBound(i));
    if (!extra.any()) return bound;
    const std::vector<GridEntry> grids = catalogFromLayout(layout);
    for (const GridRoleSpec& role : kGridRoles)
        for (const std::string& name : roleNames(role, extra[role.role]))
            if (const int i = name.empty() ? -1 : findGrid(grids, name); i >= 0)
                extras += layout.gridMemoryBound(std::size_t(i));
    return bound + extras;
}

/// fireFlags of the file's grids, passing over those the pre-read counts no active voxel
/// in (the grids that can hold fire are float and vec3 trees, which it always walks).
std::string unusedFire(const VdbLayout& layout, const std::vector<GridEntry>& grids) {
    std::vector<bool> empty;
    if (layout.grids.size() == grids.size())
        for (const VdbGridLayout& g : layout.grids) empty.push_back(g.activeVoxels == 0);
    return fireFlags(grids, empty);
}

}  // namespace

const MediumGeometry* LoadedVolume::support() const {
    return medium ? &medium->geometry() : emission ? &emission->geometry() : nullptr;
}

FieldSet LoadedVolume::fields() const {
    FieldSet f;
    if (medium) f = FieldSet(*medium);
    f.emission = emission.get();
    f.temperature = temperature.get();
    f.color = color.get();
    return f;
}

namespace {

/// The isolated reader's reply, decoded: the file's grids, each slot's index and grid.
struct Reply {
    std::vector<GridEntry> grids;
    std::array<std::int32_t, kSlots> slots;
    std::array<openvdb::GridBase::Ptr, kSlots> bySlot;
    const GridEntry& density() const { return grids[std::size_t(slots[kDensity])]; }
};

/// The density's sanitised copy (model.md §1) and what sanitising saw.
FloatGrid::Ptr sanitisedDensity(const std::string& path, Reply& reply, DensityCounts& out) {
    const GridEntry& entry = reply.density();
    openvdb::GridBase::Ptr base = std::move(reply.bySlot[kDensity]);
    Counts counts;
    FloatGrid::Ptr grid;
    if (auto f = openvdb::gridPtrCast<FloatGrid>(base)) {
        out.background = f->background();
        grid = sanitisedCopy(*f, counts);
    } else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(base)) {
        out.background = d->background();
        grid = sanitisedCopy(*d, counts);
    } else {
        throw inputError(fmt::format("{}: grid '{}' has an unsupported tree layout ({})", path, entry.label(),
                                     base->type()));
    }
    if (counts.inconsistent)
        throw inputError(fmt::format("{}: corrupt VDB file: grid '{}' has an inconsistent tree", path, entry.label()));
    out.nonFinite = counts.nonFinite;
    out.negative = counts.negative;
    out.positive = counts.positive;
    out.sum = counts.sum;
    out.max = counts.max;
    out.activeVoxels = grid->activeVoxelCount();
    out.memoryBytes = grid->memUsage();
    return grid;
}

/// What the report says of the density, whichever tree it was read into, and its
/// warnings; `emptied` says why an empty one is (a level set without interior, or empty).
void reportDensity(const Reply& reply, const VdbLayout& layout, LevelSetMode levelSets, const DensityCounts& counts,
                   LoadReport& report, std::string& emptied) {
    const GridEntry& entry = reply.density();
    report.background = counts.background;
    report.grid = entry;
    report.gridLabel = entry.label();
    report.nonFinite = counts.nonFinite;
    report.negative = counts.negative;
    if (counts.activeVoxels > 0) report.mean = counts.sum / double(counts.activeVoxels);
    report.max = counts.max;
    report.memoryBytes = counts.memoryBytes;
    if (report.nonFinite > 0)
        report.warnings.push_back(fmt::format("grid '{}': {} NaN/Inf values read as 0", entry.label(), report.nonFinite));
    if (report.background != 0)
        report.warnings.push_back(fmt::format("grid '{}': non-zero background {} ignored (inactive space reads as 0)",
                                              entry.label(), report.background));
    // A level set read as fog is empty when it has no interior, not when the file's
    // grid is: say which, with the file's own count.
    const std::size_t at = std::size_t(reply.slots[kDensity]);
    const std::uint64_t inFile = layout.grids.size() == reply.grids.size() ? layout.grids[at].activeVoxels : 0;
    emptied = entry.isLevelSet() && levelSets == LevelSetMode::Fog && inFile > 0
                  ? fmt::format("is a level set whose {} active voxels hold no interior (no value below 0), so "
                                "--levelset fog (medium.levelset) leaves no fog", inFile)
                  : "is empty";
    const std::string label = entry.label();
    if (counts.activeVoxels == 0 && reply.slots[kEmission] < 0)
        report.warnings.push_back(fmt::format("grid '{}' {}{}: the image is the background", label, emptied,
                                              emptied == "is empty" ? " (no active voxels or tiles; bounding-box "
                                                                      "metadata is not trusted)" : ""));
    else if (counts.activeVoxels > 0 && !counts.positive)
        report.warnings.push_back(fmt::format("grid '{}' holds no value above 0 in its {} active voxels: it "
                                              "renders as nothing", label, counts.activeVoxels));
}

/// The density's field (null when its grid is empty): a .nvdb's float grid natively
/// (NvdbDensity.h) where its bricks fit a brick map, else the sanitised OpenVDB tree;
/// `decodedByReader` reads the file again with the density decoded by the isolated reader.
std::shared_ptr<const DensityField> densityField(const std::string& path, const NvdbLayout* nano, Reply& reply,
                                                 const VdbLayout& layout, LevelSetMode levelSets, Interpolation interp,
                                                 LoadReport& report, std::string& emptied,
                                                 const std::function<Reply()>& decodedByReader) {
    const std::size_t index = std::size_t(reply.slots[kDensity]);
    const std::string label = reply.density().label();
    DensityCounts counts;
    std::shared_ptr<const DensityField> field;
    bool native = nano && densityReadByParent(reply.slots, [&](std::size_t i) { return readsNatively(nano->grids[i]); });
    if (native) {
        field = readNanoDensity(path, *nano, index, label, interp, counts, native);
        // Past a brick map: the OpenVDB tree, decoded where every grid of a file is, in the
        // isolated reader (a second read, for grids of over 2²⁴ bricks only).
        if (!native) reply = decodedByReader();
    }
    if (!native) {
        const FloatGrid::Ptr grid = sanitisedDensity(path, reply, counts);
        if (counts.activeVoxels > 0) field = std::make_shared<SparseField>(grid, geometryOf(path, label, *grid, interp));
    }
    reportDensity(reply, layout, levelSets, counts, report, emptied);
    return field;
}

/// model.md §8's grids into `out` (its medium already set, or null for an empty density):
/// emission and temperature (one naming the density's grid is the density's field), fire
/// without smoke, and the colour's three channels.
void addRoleFields(const std::string& path, Reply& reply, Interpolation interp, const std::string& emptied,
                   LoadReport& report, LoadedVolume& out) {
    const auto& slots = reply.slots;
    auto scalarSlot = [&](int slot, double& max) -> std::shared_ptr<const SparseField> {
        const std::int32_t i = slots[std::size_t(slot)];
        if (i < 0) return nullptr;
        max = report.max;
        // A role sharing the density's grid reads it as the same SparseField (a .nvdb's
        // shared grid is never read natively: densityReadByParent).
        if (i == slots[kDensity]) return std::dynamic_pointer_cast<const SparseField>(out.medium);
        return scalarField(path, reply.grids[std::size_t(i)], slotField(slot), reply.bySlot[std::size_t(slot)], interp,
                           report, max);
    };
    const bool empty = !out.medium;
    out.emission = scalarSlot(kEmission, report.emissionMax);
    out.temperature = scalarSlot(kTemperature, report.temperatureMax);
    if (out.emission && slots[kTemperature] >= 0 && !out.temperature) {
        report.warnings.push_back("with an empty temperature grid every temperature is 0 K: there is no emission");
        out.emission.reset();
    }
    const std::string label = reply.density().label();
    if (empty && slots[kEmission] >= 0) {
        // Fire without smoke (model.md §8: the medium is the union of both supports): no
        // density, and the engine marches the emission's support alone.
        if (out.emission) {
            report.warnings.push_back(fmt::format("grid '{}' {}: the emission renders alone, without smoke", label, emptied));
        } else {
            report.warnings.push_back(fmt::format("grid '{}' {} and so is the emission: the image is the background",
                                                  label, emptied));
        }
    }
    if (slots[kColorR] < 0) return;
    std::map<std::int32_t, std::uint64_t> nonFinite;  // per grid: a vec3 grid is one
    auto channel = [&](int c) {
        const std::int32_t i = slots[std::size_t(kColorR + c)];
        return colorChannel(path, reply.grids[std::size_t(i)], reply.bySlot[std::size_t(kColorR + c)], c, interp,
                            report, nonFinite[i]);
    };
    out.color = std::make_shared<ColorField>(ColorField{{channel(0), channel(1), channel(2)}});
    for (const auto& [i, n] : nonFinite)
        if (n > 0)
            report.warnings.push_back(fmt::format("grid '{}': {} NaN/Inf values read as 0",
                                                  reply.grids[std::size_t(i)].label(), n));
}

/// A role named without the one it needs (a scene built in code: SceneCheck words it for
/// the scene file and the flags).
void checkRoleNeeds(const ExtraGridNames& extra) {
    if (const GridRoleSpec* r = unmetNeed(extra)) {
        const GridRoleSpec& needed = gridRoleSpec(r->needs);
        throw usageError(fmt::format("a {} needs an {} (medium.{}, {}): {}", r->what, needed.what, needed.key,
                                     needed.flag, r->why));
    }
}

}  // namespace

LoadedVolume loadVolume(const std::string& path, const std::string& gridRequest, Interpolation interp,
                        LevelSetMode levelSets, const ExtraGridNames& extra) {
    checkRoleNeeds(extra);
    const auto start = std::chrono::steady_clock::now();
    // The one place file types part: a .nvdb's own pre-read and reader, then the same load.
    const bool nano = isNvdbPath(path);
    const NvdbLayout nanoLayout = nano ? readNvdbLayout(path) : NvdbLayout{};
    const VdbLayout layout = nano ? vdbLayoutOfNvdb(nanoLayout) : readVdbLayout(path);
    // The isolated reader's reply; with `densityHere` a .nvdb's float density is left to
    // this process, which reads it natively.
    auto readGrids = [&](bool densityHere) {
        const std::string bytes = runIsolated(path, readLimitsFor(layout, readBound(layout, extra)), [&] {
            return nano ? readChosenNvdb(path, nanoLayout, gridRequest, levelSets, extra, densityHere)
                        : readChosenGrid(path, layout, gridRequest, levelSets, extra);
        });
        initOpenVdb();
        Reply reply;
        decodeReply(bytes, reply.grids, reply.slots, reply.bySlot);
        return reply;
    };
    try {
        Reply reply = readGrids(nano);
        LoadReport report;
        std::string emptied;
        LoadedVolume out;
        // model.md §1 rev 3: an empty grid (the first frames of a simulation) is no error.
        out.medium = densityField(path, nano ? &nanoLayout : nullptr, reply, layout, levelSets, interp, report, emptied,
                                  [&] { return readGrids(false); });
        addRoleFields(path, reply, interp, emptied, report, out);
        if (!extra.any()) report.fireFlags = unusedFire(layout, reply.grids);
        report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        out.report = std::move(report);
        return out;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(ErrorKind::Other, fmt::format("{}: internal error handing the grid over from the reader ({})", path,
                                                  singleLine(e.what())));
    }
}

}  // namespace vdbmarch
