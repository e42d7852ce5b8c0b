/// @file VdbLayout_test.cpp
/// The bounded pre-read (volume/VdbLayout.cpp): every layout OpenVDB writes passes (each
/// value type, half floats, blosc / zip / none and active-mask compression, tiles at every
/// level, repeated names, an instance, a stream-written file, the real files), its memory
/// bound covers what OpenVDB then allocates, and each kind of corruption of the fuzzing
/// campaign is refused by name before OpenVDB sees the file: wrong file versions, huge
/// counts and lengths, moved grid positions, misaligned or duplicate root keys, forged
/// block sizes, a multi-buffer tree, and inputs that are not regular files.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <openvdb/io/Stream.h>
#include "vdbmarch/core/openvdb/Grids.h"

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"
#include "support/SharedData.h"

namespace {

using namespace vdbmarch;
using openvdb::Coord;
namespace fs = std::filesystem;

std::string refusal(const std::string& bytes) {
    try {
        checkVdbBytes("x.vdb", bytes.data(), bytes.size());
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        return e.what();
    }
    return "";
}

std::string refusalOfFile(const std::string& path) {
    try {
        readVdbLayout(path);
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        return e.what();
    }
    return "";
}

std::string fileBytes(const openvdb::GridPtrVec& grids, std::uint32_t compression, const std::string& name) {
    const std::string path = test::tempDir() + "/" + name;
    openvdb::io::File f(path);
    f.setCompression(compression);
    f.write(grids);
    return test::readFile(path);
}

openvdb::FloatGrid::Ptr smallGrid() { return test::makeBox(Coord(-3, 0, 2), Coord(9, 4, 20), 0.5f); }

template <class T>
void put(std::string& b, std::size_t at, T v) {
    std::memcpy(&b[at], &v, sizeof v);
}

/// Byte offset of the first grid's tree (its buffer count), found by searching for the
/// map type the grid uses and skipping the map.
std::size_t treeOffset(const std::string& b) {
    const std::size_t at = b.find("UniformScaleMap");
    EXPECT_NE(at, std::string::npos);
    return at + std::strlen("UniformScaleMap") + 120;
}

/// The pre-read's active-voxel count and bounds against OpenVDB's own, from the tree
/// OpenVDB built from the same bytes.
void expectActiveLikeOpenVdb(const VdbGridLayout& g, const openvdb::GridBase& grid) {
    SCOPED_TRACE(g.name);
    EXPECT_EQ(g.activeVoxels, grid.activeVoxelCount());
    const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
    if (grid.activeVoxelCount() == 0) return;
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(g.activeMin[a], box.min()[a]) << a;
        EXPECT_EQ(g.activeMax[a], box.max()[a]) << a;
    }
}

TEST(VdbLayout, EveryLayoutOpenVdbWritesPasses) {
    using namespace openvdb;
    auto f = smallGrid();
    auto h = f->deepCopy();
    h->setSaveFloatAsHalf(true);
    auto tiles = FloatGrid::create();
    tiles->setName("tiles");
    tiles->tree().addTile(1, Coord(0), 1.0f, true);
    tiles->tree().addTile(2, Coord(128, 0, 0), 2.0f, true);
    tiles->tree().addTile(3, Coord(4096, 0, 0), 3.0f, true);
    tiles->tree().setValue(Coord(-5, 3, 2), 4.0f);
    auto d = DoubleGrid::create();
    d->tree().setValue(Coord(1, 2, 3), 0.25);
    auto i = Int64Grid::create();
    i->tree().setValue(Coord(-100, 2, 3), 7);
    auto v = Vec3DGrid::create();
    v->tree().setValue(Coord(1, 2, 3), Vec3d(1, 2, 3));
    v->setSaveFloatAsHalf(true);
    auto b = BoolGrid::create();
    b->tree().setValue(Coord(1, 2, 3), true);
    auto m = MaskGrid::create();
    m->tree().setValueOn(Coord(-9, 2, 3));
    // Scattered voxels: leaves with arbitrary value-mask bits, for the active bounds.
    auto scatter = FloatGrid::create();
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> coord(-300, 300);
    for (int k = 0; k < 3000; ++k) scatter->tree().setValue(Coord(coord(rng), coord(rng), coord(rng) / 7), 1.0f);
    const GridPtrVec grids{f, h, tiles, d, i, v, b, m, scatter};
    const std::uint32_t none = io::COMPRESS_NONE, zip = io::COMPRESS_ZIP, mask = io::COMPRESS_ACTIVE_MASK,
                        blosc = io::COMPRESS_BLOSC;
    for (std::uint32_t c : {none, zip, mask, blosc | mask, zip | mask}) {
        SCOPED_TRACE(c);
        const std::string bytes = fileBytes(grids, c, "all.vdb");
        const VdbLayout layout = checkVdbBytes("all.vdb", bytes.data(), bytes.size());
        ASSERT_EQ(layout.grids.size(), grids.size());
        for (std::size_t k = 0; k < grids.size(); ++k) {
            EXPECT_TRUE(layout.grids[k].treeChecked) << k;
            // The bound covers the tree OpenVDB builds.
            EXPECT_GE(layout.gridMemoryBound(k), grids[k]->memUsage()) << k;
            expectActiveLikeOpenVdb(layout.grids[k], *grids[k]);
        }
        EXPECT_TRUE(layout.grids[1].halfFloat);
        EXPECT_EQ(layout.grids[0].leafCount, f->tree().leafCount());
    }
    // A stream-written file (no grid offsets) and an instance.
    std::ostringstream os;
    io::Stream(os).write(GridCPtrVec{f, d});
    const std::string stream = os.str();
    EXPECT_FALSE(checkVdbBytes("s.vdb", stream.data(), stream.size()).hasGridOffsets);
    auto inst = f->copyGrid();
    const std::string withInstance = fileBytes({f, inst}, io::COMPRESS_BLOSC, "inst.vdb");
    const VdbLayout li = checkVdbBytes("inst.vdb", withInstance.data(), withInstance.size());
    ASSERT_EQ(li.grids.size(), 2u);
    EXPECT_TRUE(li.grids[1].instance);
}

TEST(VdbLayout, RealFilesPassQuickly) {
    if (!fs::is_directory(VDBMARCH_SHARED_VDB_DIR)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found";
    openvdb::initialize();
    std::size_t files = 0, compared = 0;
    for (const auto& e : fs::directory_iterator(VDBMARCH_SHARED_VDB_DIR)) {
        if (e.path().extension() != ".vdb") continue;
        SCOPED_TRACE(e.path().string());
        const auto start = std::chrono::steady_clock::now();
        const VdbLayout layout = readVdbLayout(e.path().string());
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.5);
        EXPECT_FALSE(layout.grids.empty());
        for (const auto& g : layout.grids) EXPECT_TRUE(g.treeChecked) << g.name;
        // Every grid's active voxels as OpenVDB counts them in the tree it reads. getGrids()
        // lists a file's grids by name (a multimap), same names in file order.
        openvdb::io::File file(e.path().string());
        file.open(false);
        const openvdb::GridPtrVecPtr read = file.getGrids();
        ASSERT_EQ(read->size(), layout.grids.size());
        std::vector<VdbGridLayout> byName = layout.grids;
        if (layout.hasGridOffsets)
            std::stable_sort(byName.begin(), byName.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
        for (std::size_t k = 0; k < read->size(); ++k) {
            ASSERT_EQ(byName[k].name, (*read)[k]->getName());
            if (!byName[k].instance) expectActiveLikeOpenVdb(byName[k], *(*read)[k]);
            compared += byName[k].instance ? 0 : 1;
        }
        ++files;
    }
    // The shared folder holds 10 files with 35 grids that are not instances (Blender: 24).
    EXPECT_GE(files, 10u);
    EXPECT_GE(compared, 35u);
}

TEST(VdbLayout, FileVersionsOutside222To224AreRefused) {
    std::string b = fileBytes({smallGrid()}, openvdb::io::COMPRESS_BLOSC, "v.vdb");
    for (std::uint32_t v : {0u, 1u, 221u, 225u, 0xffffffffu}) {
        put(b, 8, v);
        EXPECT_NE(refusal(b).find("VDB file format"), std::string::npos) << v;
    }
}

TEST(VdbLayout, HugeCountsAndLengthsAreRefusedByName) {
    const std::string good = fileBytes({smallGrid()}, openvdb::io::COMPRESS_BLOSC, "c.vdb");
    // File metadata count at 57 (after magic 8, version 4, library 8, flag 1, UUID 36).
    std::string b = good;
    put<std::uint32_t>(b, 57, 800000000u);
    EXPECT_NE(refusal(b).find("metadata count"), std::string::npos);
    // The transform's map type length.
    b = good;
    const std::size_t map = b.find("UniformScaleMap");
    put<std::uint32_t>(b, map - 4, 0xffffffffu);
    EXPECT_NE(refusal(b).find("transform map type"), std::string::npos);
    // Root tile and child counts, right after the buffer count and the background.
    const std::size_t tree = treeOffset(good);
    b = good;
    put<std::uint32_t>(b, tree + 8, 0x7fffffffu);
    EXPECT_NE(refusal(b).find("root tile count"), std::string::npos);
    b = good;
    put<std::uint32_t>(b, tree + 12, 0x7fffffffu);
    EXPECT_NE(refusal(b).find("root child count"), std::string::npos);
    b = good;
    put<std::int32_t>(b, tree, 2);
    EXPECT_NE(refusal(b).find("buffer count"), std::string::npos);
    // The first root child's origin: misaligned, then out of range.
    b = good;
    put<std::int32_t>(b, tree + 16, 1);
    EXPECT_NE(refusal(b).find("not a multiple of 4096"), std::string::npos);
    b = good;
    put<std::int32_t>(b, tree + 16, 1 << 30);
    EXPECT_NE(refusal(b).find("index range"), std::string::npos);
}

TEST(VdbLayout, ForgedBlockSizesAndMovedPositionsAreRefused) {
    const std::string good = fileBytes({smallGrid()}, openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK, "b.vdb");
    const VdbLayout layout = checkVdbBytes("b.vdb", good.data(), good.size());
    // Grid position (the int64 three before the stream start) moved by one byte.
    std::string b = good;
    put<std::int64_t>(b, layout.grids[0].streamStart - 24, std::int64_t(layout.grids[0].streamStart) + 1);
    EXPECT_NE(refusal(b).find("spans bytes"), std::string::npos);
    // Every int64 that looks like a blosc size prefix, made negative: none may pass.
    int forged = 0;
    for (std::size_t at = layout.grids[0].streamStart; at + 24 < good.size(); ++at) {
        std::int64_t n;
        std::memcpy(&n, &good[at], 8);
        std::uint32_t nbytes, cbytes;
        std::memcpy(&nbytes, &good[at + 8 + 4], 4);
        std::memcpy(&cbytes, &good[at + 8 + 12], 4);
        // A blosc header (format version 2, at most a leaf's bytes, its own size) follows.
        if (n < 16 || n > 100000 || good[at + 8] != 2 || nbytes > 2048 || cbytes != std::uint64_t(n)) continue;
        b = good;
        put<std::int64_t>(b, at, -(std::int64_t(1) << 40));
        EXPECT_NE(refusal(b), "") << "at " << at;
        b = good;
        put<std::int64_t>(b, at, n + 1);
        EXPECT_NE(refusal(b), "") << "at " << at;
        ++forged;
    }
    EXPECT_GT(forged, 0);
    // Truncation anywhere.
    for (std::size_t len : {std::size_t(0), std::size_t(7), std::size_t(60), good.size() / 2, good.size() - 1})
        EXPECT_NE(refusal(good.substr(0, len)), "") << len;
}

TEST(VdbLayout, OnlyRegularFilesAreRead) {
    test::CliScratch dir;
    const std::string fifo = dir.file("in.vdb");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const auto start = std::chrono::steady_clock::now();
    EXPECT_NE(refusalOfFile(fifo).find("is a FIFO"), std::string::npos);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
    EXPECT_NE(refusalOfFile("/dev/zero").find("character device"), std::string::npos);
    EXPECT_NE(refusalOfFile(dir.path()).find("is a directory"), std::string::npos);
    EXPECT_NE(refusalOfFile(dir.file("missing.vdb")).find("no such file"), std::string::npos);
    const std::string withNul = dir.file("a") + std::string(1, '\0') + "b.vdb";
    EXPECT_NE(refusalOfFile(withNul).find("NUL"), std::string::npos);
}

}  // namespace
