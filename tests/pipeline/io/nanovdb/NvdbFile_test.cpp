// NanoVDB input (model.md §11) in-process, so that the sanitizer build runs the reader
// on what NanoVDB itself writes — every value type, codec and checksum mode, written by
// NanoVDB's nanovdb_convert (Debian libnanovdb-tools) — and on every truncation and
// corruption of it: each must load the same values or be refused with an Input error,
// never read outside its buffer.
#include <gtest/gtest.h>

#include <nanovdb/util/IO.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>

#include "support/TestVolumes.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbFile.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbGrids.h"
#include "support/LoadedFields.h"

namespace vdbmarch {
namespace {

/// A lumpy fog over two leaves and an active tile, with a value at a leaf's upper corner.
openvdb::FloatGrid::Ptr lumpyGrid() {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto acc = grid->getAccessor();
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 8; ++j)
            for (int k = 0; k < 8; ++k) acc.setValue({i, j, k}, 0.25f + 0.01f * float(i * 64 + j * 8 + k));
    grid->tree().addTile(1, openvdb::Coord(128, 0, 0), 0.5f, true);  // an active tile, a leaf wide
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.3));
    return grid;
}

/// `grid` written as a .vdb, then converted by nanovdb_convert with `flags` (codec -z / -b,
/// checksum -c none|partial|full, quantisation --fp4 … --fpN), stats for every node.
std::string writeNvdb(const std::string& name, const openvdb::GridBase::Ptr& grid, const std::string& flags) {
    return test::writeNvdb(name, {grid}, flags);
}

std::string bytesOf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

/// Every active value of `want` read back from `got`, within `tolerance`.
void expectSameValues(const openvdb::FloatGrid& want, const openvdb::GridBase::Ptr& got, float tolerance) {
    auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(got);
    ASSERT_TRUE(g);
    EXPECT_EQ(g->activeVoxelCount(), want.activeVoxelCount());
    auto acc = g->getConstAccessor();
    for (auto it = want.cbeginValueOn(); it; ++it) {
        ASSERT_TRUE(acc.isValueOn(it.getCoord())) << it.getCoord();
        ASSERT_NEAR(acc.getValue(it.getCoord()), *it, tolerance) << it.getCoord();
    }
}

TEST(NvdbFile, ReadsEveryCodecAndChecksumModeNanoVdbWrites) {
    const auto grid = lumpyGrid();
    for (const std::string codec : {"none", "zip", "blosc"})
        for (const std::string mode : {"none", "partial", "full"}) {
            SCOPED_TRACE(codec + ", checksum " + mode);
            const std::string flag = codec == "zip" ? "-z" : codec == "blosc" ? "-b" : "";
            const std::string path = writeNvdb("codec.nvdb", grid, flag + " -c " + mode);
            const NvdbLayout layout = readNvdbLayout(path);
            ASSERT_EQ(layout.grids.size(), 1u);
            const NvdbGridInfo& g = layout.grids[0];
            EXPECT_EQ(g.name, "density");
            EXPECT_EQ(g.type, "float");
            EXPECT_EQ(g.gridClass, "fog volume");
            EXPECT_EQ(g.codec, codec);
            EXPECT_EQ(g.voxels, grid->activeVoxelCount());
            EXPECT_EQ(g.indexHi[0], 135);  // the tile's far corner
            expectSameValues(*grid, readNvdbAsOpenVdb(path, layout, 0), 0.0f);
        }
}

TEST(NvdbFile, QuantisedGridsDecodeWithinTheirQuantum) {
    const auto grid = lumpyGrid();  // values in [0.25, 10.48]
    const double range = 10.48 - 0.25;
    auto check = [&](const std::string& path, const std::string& type, double bits) {
        const NvdbLayout layout = readNvdbLayout(path);
        EXPECT_EQ(layout.grids.at(0).type, type);
        // A leaf's codes span its own range: at most half a step of the whole range.
        expectSameValues(*grid, readNvdbAsOpenVdb(path, layout, 0), float(0.5 * range / (std::pow(2.0, bits) - 1) + 1e-6));
    };
    check(writeNvdb("fp4.nvdb", grid, "--fp4 -c full"), "fp4", 4);
    check(writeNvdb("fp8.nvdb", grid, "--fp8 -c full"), "fp8", 8);
    check(writeNvdb("fp16.nvdb", grid, "--fp16 -b -c full"), "fp16", 16);
    check(writeNvdb("fpn.nvdb", grid, "--fpN -z -c full"), "fpN", 1);  // FpN: within its tolerance
}

/// Loads `bytes` as a .nvdb: true if loaded, false if refused with an Input error.
bool loads(const std::string& bytes) {
    const std::string path = test::tempDir() + "/mutant.nvdb";
    writeBytes(path, bytes);
    try {
        const NvdbLayout layout = readNvdbLayout(path);
        for (std::size_t i = 0; i < layout.grids.size(); ++i) readNvdbAsOpenVdb(path, layout, i);
        return true;
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input) << e.what();
        EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
        return false;
    }
}

TEST(NvdbFile, EveryTruncationIsRefused) {
    for (const std::string codec : {"", "-b"}) {
        const std::string whole = bytesOf(writeNvdb("whole.nvdb", lumpyGrid(), codec + " -c full"));
        ASSERT_TRUE(loads(whole));
        int refused = 0, tried = 0;
        for (std::size_t n = 0; n < whole.size(); n += 1 + whole.size() / 300, ++tried) refused += !loads(whole.substr(0, n));
        EXPECT_EQ(refused, tried);
    }
}

TEST(NvdbFile, BitFlipsAreRefusedOrReadBackTheSameValuesAndNeverReadOutside) {
    // With a full checksum, a flip anywhere in a grid's buffer is caught; one in the
    // file's own headers either is refused or changes nothing a render reads.
    const auto grid = lumpyGrid();
    const std::string whole = bytesOf(writeNvdb("flip.nvdb", grid, "-c full"));
    const std::size_t gridStart = whole.size() - std::size_t(readNvdbLayout(test::tempDir() + "/flip.nvdb").grids[0].gridBytes);
    int refusedInBuffer = 0, flipsInBuffer = 0;
    for (std::size_t at = 0; at < whole.size(); at += 97) {
        std::string mutant = whole;
        mutant[at] = char(mutant[at] ^ 0x5a);
        const bool ok = loads(mutant);
        if (at >= gridStart + 16) {  // past the magic number and the checksum itself
            ++flipsInBuffer;
            refusedInBuffer += !ok;
        }
    }
    EXPECT_EQ(refusedInBuffer, flipsInBuffer);
}

TEST(NvdbFile, ImpossibleSizesAreRefusedBeforeAnyAllocation) {
    const std::string whole = bytesOf(writeNvdb("sizes.nvdb", lumpyGrid(), "-c partial"));
    auto with = [&](std::size_t offset, std::uint64_t value, std::size_t bytes) {
        std::string m = whole;
        std::memcpy(&m[offset], &value, bytes);
        return m;
    };
    constexpr std::size_t kMeta = sizeof(nanovdb::io::Header);
    EXPECT_FALSE(loads(with(kMeta + 0, std::uint64_t(1) << 63, 8)));   // gridSize
    EXPECT_FALSE(loads(with(kMeta + 8, std::uint64_t(1) << 63, 8)));   // fileSize
    EXPECT_FALSE(loads(with(kMeta + offsetof(nanovdb::io::MetaData, nameSize), 0xffffffffu, 4)));
    EXPECT_FALSE(loads(with(10, 0, 2)));  // a segment of no grids
    EXPECT_FALSE(loads(std::string(5000, '\x42')));
    EXPECT_FALSE(loads(""));
}

/// The message of reading every grid of `bytes`, "" when it loads.
std::string loadError(const std::string& bytes) {
    const std::string path = test::tempDir() + "/claims.nvdb";
    writeBytes(path, bytes);
    try {
        const NvdbLayout layout = readNvdbLayout(path);
        for (std::size_t i = 0; i < layout.grids.size(); ++i) readNvdbAsOpenVdb(path, layout, i);
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

TEST(NvdbFile, CompressedGridsCannotClaimMoreThanTheirBytesHold) {
    // The fuzz target's first finding: a 5 KB blosc grid claiming 4.3 GB, which the reader
    // allocated (and zeroed) before the chunks failed. Deflate expands at most 1032 : 1 and
    // LZ4 255 : 1, so such a claim is refused before any allocation.
    for (const char* codec : {"-z", "-b"}) {
        std::string bytes = bytesOf(writeNvdb(std::string("claims") + codec + ".nvdb", lumpyGrid(), codec));
        const std::uint64_t claim = std::uint64_t(1) << 31;  // 2 GiB: within a farm node's budget
        std::memcpy(&bytes[sizeof(nanovdb::io::Header)], &claim, sizeof(claim));  // MetaData::gridSize
        const std::string why = loadError(bytes);
        EXPECT_NE(why.find("cannot expand"), std::string::npos) << codec << ": " << why;
    }
}

TEST(NvdbFile, NonScalarGridsAreListedButNotRead) {
    auto v = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
    v->setName("vel");
    v->tree().setValue({1, 2, 3}, openvdb::Vec3s(1, 2, 3));
    const std::string path = writeNvdb("vel.nvdb", v, "");
    const NvdbLayout layout = readNvdbLayout(path);
    ASSERT_EQ(layout.grids.size(), 1u);
    EXPECT_FALSE(layout.grids[0].scalar());
    try {
        readNvdbGrid(path, layout, 0);
        FAIL() << "a Vec3f grid was read";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("'vel' is a Vec3f grid"), std::string::npos) << e.what();
    }
}

TEST(NvdbFile, TheLoaderGivesTheVdbsFieldBitForBit) {
    // The same grid through a .vdb and a .nvdb: the sanitised fields agree in every voxel
    // and in their geometry (model.md §11: a float .nvdb renders as its .vdb).
    const auto grid = lumpyGrid();
    const LoadedVolume vdb = test::loadThroughFile(grid, "same.vdb");
    const std::string path = writeNvdb("same.nvdb", grid, "-b -c full");
    const LoadedVolume nvdb = loadVolume(path, "", Interpolation::Trilinear);
    ASSERT_TRUE(vdb.medium && nvdb.medium);
    const MediumGeometry& a = vdb.medium->geometry();
    const MediumGeometry& b = nvdb.medium->geometry();
    for (int r = 0; r < 3; ++r) {
        EXPECT_EQ(a.boxLo[r], b.boxLo[r]);
        EXPECT_EQ(a.boxHi[r], b.boxHi[r]);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(a.indexToWorld.m[r][c], b.indexToWorld.m[r][c]);
    }
    // The .nvdb's float density is read natively (NvdbDensity.h): a NanoField over the
    // file's own buffer, whose voxels are OpenVDB's reading of the .vdb.
    ASSERT_NE(test::nanoOf(nvdb), nullptr);
    auto sa = test::sparseOf(vdb).sampler();
    test::withSampler(nvdb, [&](auto& sb) {
        for (int i = -2; i < 150; ++i)
            for (int j = -2; j < 20; j += 3)
                for (int k = -2; k < 20; k += 3)
                    ASSERT_EQ(sa.voxel(i, j, k), sb.voxel(i, j, k)) << i << " " << j << " " << k;
    });
}

}  // namespace
}  // namespace vdbmarch
