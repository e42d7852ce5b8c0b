#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>

#include <cstring>
#include <type_traits>
#include <istream>
#include <ostream>
#include <streambuf>

#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tree/LeafManager.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/pipeline/io/openvdb/IsolatedRead.h"
#include "vdbmarch/pipeline/io/openvdb/VdbFile.h"

namespace vdbmarch {

namespace {

using openvdb::FloatGrid;
using openvdb::FloatTree;


/// A usable grid: the default choice may skip what a named request must refuse.
std::string unusableReason(const GridEntry& g, LevelSetMode levelSets) {
    if (!g.isScalar()) return fmt::format("is {}, not a scalar float or double grid", g.valueType);
    if (g.isLevelSet() && levelSets == LevelSetMode::Refuse)
        return "is a level set (a signed distance field), not a fog volume: render it as fog with --levelset fog "
               "(scene: medium.levelset)";
    if (!g.linearTransform) return "has a non-linear (frustum) transform, which vdbmarch does not support";
    return {};
}

struct Counts {
    std::atomic<std::uint64_t> nonFinite{0}, negative{0};
    std::atomic<bool> inconsistent{false};
};

inline float sanitise(double v, std::uint64_t& nonFinite, std::uint64_t& negative) {
    if (!std::isfinite(v)) {
        ++nonFinite;
        return 0.0f;
    }
    if (v < 0) {
        ++negative;
        return 0.0f;
    }
    const float f = static_cast<float>(v);
    return std::isfinite(f) ? f : (++nonFinite, 0.0f);
}

/// Copies the active topology of `src` into a float tree whose inactive values are all 0
/// and whose active values are sanitised (model.md §1), leaf by leaf in parallel.
template <class SrcGridT>
FloatGrid::Ptr sanitisedCopy(const SrcGridT& src, Counts& counts) {
    auto out = FloatGrid::create(std::make_shared<FloatTree>(src.tree(), 0.0f, openvdb::TopologyCopy()));
    out->setTransform(src.transform().copy());
    out->setName(src.getName());

    openvdb::tree::LeafManager<FloatTree> leaves(out->tree());
    leaves.foreach([&](FloatTree::LeafNodeType& leaf, std::size_t) {
        std::uint64_t nf = 0, neg = 0;
        const auto* srcLeaf = src.tree().probeConstLeaf(leaf.origin());
        if (!srcLeaf) {
            // The copy's topology came from src, so this means src's tree is inconsistent
            // (checkTopology refuses that before we get here).
            counts.inconsistent = true;
            return;
        }
        for (auto it = leaf.beginValueOn(); it; ++it)
            it.setValue(sanitise(double(srcLeaf->getValue(it.pos())), nf, neg));
        counts.nonFinite += nf;
        counts.negative += neg;
    });
    // Active tiles above the leaf level read as their (sanitised) value.
    auto tiles = out->tree().beginValueOn();
    tiles.setMaxDepth(FloatTree::ValueOnIter::LEAF_DEPTH - 1);
    typename SrcGridT::ConstAccessor acc = src.getConstAccessor();
    std::uint64_t nf = 0, neg = 0;
    for (; tiles; ++tiles) tiles.setValue(sanitise(double(acc.getValue(tiles.getCoord())), nf, neg));
    counts.nonFinite += nf;
    counts.negative += neg;
    return out;
}

Affine affineOf(const openvdb::math::Transform& xf) {
    const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    Affine a;
    // OpenVDB multiplies row vectors (p' = p·M); Affine multiplies column vectors.
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) a.m[r][c] = m(c, r);
    a.t = Vec3(m(3, 0), m(3, 1), m(3, 2));
    return a;
}

/// The default grid of scene.md; when it had to read a grid to see it is non-empty, that
/// grid comes back in `read` so it is not read twice.
int chooseDefault(const std::string& path, const std::vector<GridEntry>& grids, openvdb::io::File& file,
                  LevelSetMode levelSets, openvdb::GridBase::Ptr& read) {
    const int density = findGrid(grids, "density");
    if (density >= 0) return density;
    bool sawLevelSet = false;
    int firstEmpty = -1;
    for (std::size_t i = 0; i < grids.size(); ++i) {
        const auto& g = grids[i];
        if (!g.isScalar()) continue;
        if (g.isLevelSet() && levelSets == LevelSetMode::Refuse) {
            sawLevelSet = true;
            continue;
        }
        if (g.gridClass != "fog volume" && g.gridClass != "unknown" && !g.isLevelSet()) continue;
        // Emptiness needs the tree: metadata such as file_bbox can lie.
        auto grid = file.readGrid(uniqueReadName(g));
        if (grid->activeVoxelCount() == 0) {
            if (firstEmpty < 0) firstEmpty = static_cast<int>(i);
            continue;
        }
        read = grid;
        return static_cast<int>(i);
    }
    if (grids.empty()) throw inputError(fmt::format("{}: the file holds no grids", path));
    if (firstEmpty >= 0) return firstEmpty;  // every fog grid empty: the first one, rendered as the background
    if (sawLevelSet)
        throw inputError(fmt::format("{}: no fog volume to render, only level set grids (render them as fog with "
                                     "--levelset fog, scene: medium.levelset); grids: {}", path, describeGrids(grids)));
    throw inputError(fmt::format("{}: no scalar grid (float or double fog volume) to render; grids: {}", path,
                                 describeGrids(grids)));
}

/// Refuses a medium whose world box is not finite, or lies so far from the origin
/// relative to its size that world positions along a ray lose all precision.
void checkPlacement(const std::string& path, const std::string& label, const MediumGeometry& g) {
    Vec3 lo, hi;
    g.worldBounds(lo, hi);
    double far = 0, extent = 0;
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(lo[i]) || !std::isfinite(hi[i]))
            throw inputError(fmt::format("{}: grid '{}' has a transform that places it at non-finite world positions",
                                         path, label));
        far = std::max({far, std::abs(lo[i]), std::abs(hi[i])});
        extent = std::max(extent, hi[i] - lo[i]);
    }
    if (!(extent > 0) || far > 1e12 * extent)
        throw inputError(fmt::format("{}: grid '{}' is {:g} across but {:g} from the origin: world positions would lose "
                                     "their precision (corrupt transform?)", path, label, extent, far));
}

/// Streams into a std::string without the copy std::ostringstream::str() makes.
class StringSink final : public std::streambuf {
public:
    explicit StringSink(std::string& s) : mS(s) {}

protected:
    int_type overflow(int_type c) override {
        if (!traits_type::eq_int_type(c, traits_type::eof())) mS.push_back(traits_type::to_char_type(c));
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char* p, std::streamsize n) override {
        mS.append(p, std::size_t(n));
        return n;
    }

private:
    std::string& mS;
};

/// Reads from memory without copying it.
class MemorySource final : public std::streambuf {
public:
    MemorySource(const char* p, std::size_t n) {
        char* b = const_cast<char*>(p);
        setg(b, b, b + n);
    }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
        const off_type base = dir == std::ios_base::beg ? 0 : dir == std::ios_base::cur ? gptr() - eback() : egptr() - eback();
        const off_type to = base + off;
        if (to < 0 || to > egptr() - eback()) return pos_type(off_type(-1));
        setg(eback(), eback() + to, egptr());
        return pos_type(to);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }
};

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

std::string readChosenGrid(const std::string& path, const VdbLayout& layout, const std::string& gridRequest,
                           LevelSetMode levelSets) {
    VdbFile vdb = openVdbFile(path, layout);
    openvdb::io::File* file = vdb.file.get();
    try {
        const std::vector<GridEntry> grids = catalogFromMetadata(readAllMetadata(vdb));
        int index;
        openvdb::GridBase::Ptr base;
        if (gridRequest.empty()) {
            index = chooseDefault(path, grids, *file, levelSets, base);
        } else {
            index = findGrid(grids, gridRequest);
            if (index < 0)
                throw inputError(fmt::format("{}: no grid named '{}'; grids: {}", path, gridRequest, describeGrids(grids)));
        }
        const GridEntry& entry = grids[index];
        if (const std::string why = unusableReason(entry, levelSets); !why.empty())
            throw inputError(fmt::format("{}: grid '{}' {}; grids: {}", path, entry.label(), why, describeGrids(grids)));

        if (!base) base = file->readGrid(uniqueReadName(entry));
        checkTransform(path, entry.label(), base->transform());
        checkTopology(path, entry.label(), *base);
        if (entry.isLevelSet()) base->apply<openvdb::TypeList<openvdb::FloatGrid, openvdb::DoubleGrid>>(ToFog{});

        std::string out;
        const std::string catalog = catalogToJson(grids);
        const std::uint64_t n = catalog.size();
        out.append(reinterpret_cast<const char*>(&n), sizeof n).append(catalog);
        const std::int32_t i32 = index;
        out.append(reinterpret_cast<const char*>(&i32), sizeof i32);
        base->setSaveFloatAsHalf(false);  // values are floats now: no conversion either way
        StringSink sink(out);
        std::ostream os(&sink);
        openvdb::io::Stream stream(os);
        stream.setCompression(openvdb::io::COMPRESS_NONE);
        stream.write(openvdb::GridCPtrVec{base});
        os.flush();
        return out;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw inputError(fmt::format("{}: cannot read grid data ({}); the file may be truncated or corrupt", path,
                                     singleLine(e.what())));
    }
}

/// The child's reply: the catalogue (JSON), the chosen grid's index, then the grid as an
/// OpenVDB stream. Our own child wrote it; a malformed one is a bug, reported as such.
openvdb::GridBase::Ptr decodeReply(const std::string& reply, std::vector<GridEntry>& grids, std::int32_t& index) {
    std::uint64_t n = 0;
    if (reply.size() < sizeof n) throw std::runtime_error("short reply");
    std::memcpy(&n, reply.data(), sizeof n);
    if (n > reply.size() - sizeof n - sizeof index) throw std::runtime_error("short reply");
    grids = catalogFromJson(reply.substr(sizeof n, n));
    std::memcpy(&index, reply.data() + sizeof n + n, sizeof index);
    if (index < 0 || std::size_t(index) >= grids.size()) throw std::runtime_error("bad grid index");
    const std::size_t at = sizeof n + n + sizeof index;
    MemorySource src(reply.data() + at, reply.size() - at);
    std::istream is(&src);
    openvdb::io::Stream stream(is, /*delayLoad=*/false);
    const openvdb::GridPtrVecPtr read = stream.getGrids();
    if (!read || read->size() != 1) throw std::runtime_error("no grid in the reply");
    return read->front();
}

/// The medium's geometry (model.md §1) from the grid's transform and active voxels.
MediumGeometry geometryOf(const std::string& path, const std::string& label, const FloatGrid& grid,
                          Interpolation interp) {
    MediumGeometry geom;
    geom.indexToWorld = affineOf(grid.transform());
    if (!(std::abs(geom.indexToWorld.determinant()) > 0))
        throw inputError(fmt::format("{}: grid '{}' has a singular transform", path, label));
    geom.worldToIndex = geom.indexToWorld.inverse();
    geom.voxelSize = std::min({length(geom.indexToWorld.column(0)), length(geom.indexToWorld.column(1)),
                               length(geom.indexToWorld.column(2))});
    const openvdb::CoordBBox bbox = grid.evalActiveVoxelBoundingBox();
    for (int i = 0; i < 3; ++i) {
        geom.activeLo[i] = bbox.min()[i];
        geom.activeHi[i] = bbox.max()[i];
    }
    geom.activeVoxels = grid.activeVoxelCount();
    geom.setSupport(interp);
    checkPlacement(path, label, geom);
    return geom;
}

}  // namespace

LoadedVolume loadVolume(const std::string& path, const std::string& gridRequest, Interpolation interp,
                        LevelSetMode levelSets) {
    const auto start = std::chrono::steady_clock::now();
    const VdbLayout layout = readVdbLayout(path);
    // The default choice may read several grids one after another; bound by the largest.
    std::uint64_t bound = 0;
    for (std::size_t i = 0; i < layout.grids.size(); ++i) bound = std::max(bound, layout.gridMemoryBound(i));
    const std::string reply = runIsolated(path, readLimitsFor(layout, bound),
                                          [&] { return readChosenGrid(path, layout, gridRequest, levelSets); });
    initOpenVdb();
    try {
        std::vector<GridEntry> grids;
        std::int32_t index = -1;
        openvdb::GridBase::Ptr base = decodeReply(reply, grids, index);
        const GridEntry& entry = grids[std::size_t(index)];

        Counts counts;
        LoadReport report;
        FloatGrid::Ptr grid;
        if (auto f = openvdb::gridPtrCast<FloatGrid>(base)) {
            report.background = f->background();
            grid = sanitisedCopy(*f, counts);
        } else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(base)) {
            report.background = d->background();
            grid = sanitisedCopy(*d, counts);
        } else {
            throw inputError(fmt::format("{}: grid '{}' has an unsupported tree layout ({})", path, entry.label(),
                                         base->type()));
        }
        base.reset();
        if (counts.inconsistent)
            throw inputError(fmt::format("{}: corrupt VDB file: grid '{}' has an inconsistent tree", path, entry.label()));
        // model.md §1 rev 3: an empty grid (the first frames of a simulation) is no error.
        const bool empty = grid->activeVoxelCount() == 0;

        report.grid = entry;
        report.gridLabel = entry.label();
        report.nonFinite = counts.nonFinite;
        report.negative = counts.negative;
        report.memoryBytes = grid->memUsage();
        if (report.nonFinite > 0)
            report.warnings.push_back(fmt::format("grid '{}': {} NaN/Inf values read as 0", entry.label(), report.nonFinite));
        if (report.background != 0)
            report.warnings.push_back(fmt::format("grid '{}': non-zero background {} ignored (inactive space reads as 0)",
                                                  entry.label(), report.background));
        if (empty)
            report.warnings.push_back(fmt::format("grid '{}' is empty (no active voxels or tiles; bounding-box "
                                                  "metadata is not trusted): the image is the background",
                                                  entry.label()));
        report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

        LoadedVolume out;
        if (!empty) out.medium = std::make_shared<SparseField>(grid, geometryOf(path, entry.label(), *grid, interp));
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
