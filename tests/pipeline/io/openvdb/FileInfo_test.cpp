/// @file FileInfo_test.cpp
/// `info` from the pre-read alone (FileInfo.h's reportsFromLayout: no OpenVDB, no voxel
/// values decoded) against OpenVDB's own reading of the same file (OpenVdbInspect.h:
/// GridBase's name, class and half flag, Transform's voxel size and indexToWorld, the
/// tree's activeVoxelCount and evalActiveVoxelBoundingBox): on every real file, and on
/// generated grids with each linear map type OpenVDB registers, odd metadata, empty and
/// repeated grids. What the pre-read cannot describe (a frustum map, an instance, a name
/// stored as a number) is left to OpenVDB, and a transform that cannot place voxels is
/// refused alike. The active values `info` decodes itself (zip, blosc, half, every
/// per-node compression header, tiles at every level) are checked against OpenVDB's own
/// decoding of the same grids (its value iterator), and a grid OpenVDB cannot read is listed as
/// unreadable beside the others.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <openvdb/math/Maps.h>
#include <openvdb/math/Transform.h>
#include "vdbmarch/core/openvdb/Grids.h"

#include "support/SharedData.h"
#include "support/TestVolumes.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"
#include "vdbmarch/pipeline/io/openvdb/OpenVdbInspect.h"

namespace {

using namespace vdbmarch;
using openvdb::Coord;
namespace fs = std::filesystem;

void expectNear(const std::array<double, 3>& a, const std::array<double, 3>& b, const char* what) {
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(a[k], b[k], 1e-12 * std::max(1.0, std::abs(b[k]))) << what << " " << k;
}

/// Every field of `info` from the pre-read equals OpenVDB's; returns false when the
/// pre-read leaves the file to OpenVDB.
bool layoutMatchesOpenVdb(const std::string& path) {
    const auto fromLayout = reportsFromLayout(path, readVdbLayout(path));
    if (!fromLayout) return false;
    const std::vector<GridReport> fromOpenVdb = inspectWithOpenVdb(path);
    EXPECT_EQ(fromLayout->size(), fromOpenVdb.size());
    for (std::size_t i = 0; i < fromLayout->size() && i < fromOpenVdb.size(); ++i) {
        const GridReport &a = (*fromLayout)[i], &b = fromOpenVdb[i];
        SCOPED_TRACE(path + ": grid " + std::to_string(i) + " " + b.entry.label());
        EXPECT_EQ(a.entry.name, b.entry.name);
        EXPECT_EQ(a.entry.nameIndex, b.entry.nameIndex);
        EXPECT_EQ(a.entry.sameNameCount, b.entry.sameNameCount);
        EXPECT_EQ(a.entry.valueType, b.entry.valueType);
        EXPECT_EQ(a.entry.gridClass, b.entry.gridClass);
        EXPECT_EQ(a.entry.halfStored, b.entry.halfStored);
        EXPECT_EQ(a.entry.linearTransform, b.entry.linearTransform);
        EXPECT_EQ(a.transform, b.transform);
        expectNear(a.voxelSize, b.voxelSize, "voxel size");
        EXPECT_EQ(a.activeVoxels, b.activeVoxels);
        EXPECT_EQ(a.empty, b.empty);
        if (a.empty || b.empty) continue;
        EXPECT_EQ(a.indexMin, b.indexMin);
        EXPECT_EQ(a.indexMax, b.indexMax);
        expectNear(a.worldMin, b.worldMin, "world min");
        expectNear(a.worldMax, b.worldMax, "world max");
    }
    return true;
}

std::string writeGrids(const openvdb::GridPtrVec& grids, const std::string& name) {
    const std::string path = test::tempDir() + "/" + name;
    openvdb::io::File f(path);
    f.write(grids);
    return path;
}

openvdb::FloatGrid::Ptr boxWith(openvdb::math::MapBase::Ptr map, const std::string& name) {
    auto g = test::makeBox(Coord(-3, 0, 2), Coord(9, 4, 20), 0.5f);
    g->setTransform(std::make_shared<openvdb::math::Transform>(map));
    g->setName(name);
    return g;
}

TEST(FileInfo, FromThePreReadEqualsOpenVdbOnEveryRealFile) {
    if (!fs::is_directory(VDBMARCH_SHARED_VDB_DIR)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found";
    std::size_t described = 0, files = 0;
    for (const auto& e : fs::directory_iterator(VDBMARCH_SHARED_VDB_DIR)) {
        if (e.path().extension() != ".vdb") continue;
        ++files;
        described += layoutMatchesOpenVdb(e.path().string()) ? 1 : 0;
    }
    // Every file of the shared folder is one the pre-read describes alone.
    EXPECT_GE(files, 10u);
    EXPECT_EQ(described, files);
}

TEST(FileInfo, FromThePreReadEqualsOpenVdbForEveryLinearMapAndOddMetadata) {
    using namespace openvdb::math;
    openvdb::initialize();
    Mat4d affine = Mat4d::identity();
    affine.preRotate(X_AXIS, 0.3);
    affine.preRotate(Z_AXIS, -1.1);
    affine.preScale(Vec3d(0.5, 2.0, 0.25));
    affine.postTranslate(Vec3d(1.5, -2, 7));
    const Mat3d turn = openvdb::math::rotation<Mat3d>(Vec3d(1, 2, 3).unit(), 0.7);
    openvdb::GridPtrVec grids{
        boxWith(std::make_shared<AffineMap>(affine), "affine"),
        boxWith(std::make_shared<UnitaryMap>(turn), "unitary"),
        boxWith(std::make_shared<ScaleMap>(Vec3d(0.1, -0.2, 0.3)), "scale"),
        boxWith(std::make_shared<UniformScaleMap>(0.04), "uniform"),
        boxWith(std::make_shared<ScaleTranslateMap>(Vec3d(0.1, 0.2, 0.3), Vec3d(-4, 5, 6)), "scale translate"),
        boxWith(std::make_shared<UniformScaleTranslateMap>(0.7, Vec3d(1, 2, 3)), "uniform translate"),
        boxWith(std::make_shared<TranslationMap>(Vec3d(10, 20, 30)), "translation")};
    // Metadata as OpenVDB reads it back: a class trimmed and lower-cased, a class of
    // another type (no class), half floats, an unnamed grid, repeated names, empty grids.
    auto spaced = boxWith(std::make_shared<UniformScaleMap>(1.0), "spaced");
    spaced->insertMeta("class", openvdb::StringMetadata("  Level SET \t"));
    auto numeric = boxWith(std::make_shared<UniformScaleMap>(1.0), "numeric class");
    numeric->removeMeta("class");
    numeric->insertMeta("class", openvdb::Int32Metadata(2));
    auto half = boxWith(std::make_shared<UniformScaleMap>(1.0), "half");
    half->setSaveFloatAsHalf(true);
    half->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto unnamed = boxWith(std::make_shared<UniformScaleMap>(1.0), "");
    auto emptyGrid = openvdb::DoubleGrid::create();
    emptyGrid->setName("twice");
    auto vectors = openvdb::Vec3SGrid::create();
    vectors->setName("twice");
    vectors->tree().setValue(Coord(100, -200, 300), openvdb::Vec3s(1, 2, 3));
    auto mask = openvdb::MaskGrid::create();
    mask->setName("mask");
    mask->tree().addTile(2, Coord(4096, 0, 0), true, true);
    grids.insert(grids.end(), {spaced, numeric, half, unnamed, emptyGrid, vectors, mask});
    const std::string path = writeGrids(grids, "maps.vdb");
    ASSERT_TRUE(layoutMatchesOpenVdb(path));
    const auto reports = reportsFromLayout(path, readVdbLayout(path));
    ASSERT_EQ(reports->size(), grids.size());
    EXPECT_EQ((*reports)[7].entry.gridClass, "level set");
    EXPECT_EQ((*reports)[8].entry.gridClass, "unknown");
    EXPECT_TRUE((*reports)[9].entry.halfStored);
    EXPECT_EQ((*reports)[12].entry.label(), "twice[1]");
    EXPECT_TRUE((*reports)[11].empty);
    EXPECT_EQ((*reports)[13].activeVoxels, 128u * 128u * 128u);
}

TEST(FileInfo, WhatOnlyOpenVdbCanSayIsLeftToIt) {
    using namespace openvdb::math;
    openvdb::initialize();
    auto plain = boxWith(std::make_shared<UniformScaleMap>(0.5), "plain");
    auto frustum = boxWith(std::make_shared<NonlinearFrustumMap>(openvdb::BBoxd(Vec3d(0), Vec3d(32)), 0.5, 2.0),
                           "frustum");
    auto numericName = boxWith(std::make_shared<UniformScaleMap>(0.5), "n");
    const std::string withInstance = writeGrids({plain, plain->copyGrid()}, "instance.vdb");
    for (const std::string& path : {writeGrids({plain, frustum}, "frustum.vdb"), withInstance}) {
        SCOPED_TRACE(path);
        EXPECT_FALSE(reportsFromLayout(path, readVdbLayout(path)));
        EXPECT_EQ(inspectWithOpenVdb(path).size(), 2u);
    }
    numericName->insertMeta("is_saved_as_half_float", openvdb::Int32Metadata(1));
    const std::string odd = writeGrids({numericName}, "odd.vdb");
    EXPECT_FALSE(reportsFromLayout(odd, readVdbLayout(odd)));
    EXPECT_TRUE(inspectWithOpenVdb(odd).at(0).entry.halfStored) << "OpenVDB's asBool of an int";
}

TEST(FileInfo, ATransformThatCannotPlaceVoxelsIsRefusedAlike) {
    using namespace openvdb::math;
    openvdb::initialize();
    const std::string path =
        writeGrids({boxWith(std::make_shared<ScaleMap>(Vec3d(1, 1e16, 1)), "huge")}, "huge.vdb");
    std::string layoutError, openVdbError;
    try {
        reportsFromLayout(path, readVdbLayout(path));
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        layoutError = e.what();
    }
    try {
        inspectWithOpenVdb(path);
    } catch (const Error& e) {
        openVdbError = e.what();
    }
    EXPECT_NE(layoutError.find("unusable transform: matrix entry (1, 1) is 1e+16"), std::string::npos) << layoutError;
    EXPECT_EQ(layoutError, openVdbError);
}

}  // namespace

namespace {

/// The decoded values of every float and double grid of `path` against OpenVDB's
/// iteration of its active values (tiles weighted by their voxels); returns how
/// many grids were compared.
int valuesMatchOpenVdb(const std::string& path) {
    openvdb::initialize();
    const VdbLayout layout = readVdbLayout(path, /*decodeValues=*/true);
    openvdb::io::File file(path);
    file.open(false);
    const std::vector<GridEntry> entries = catalogFromLayout(layout);
    int compared = 0;
    for (std::size_t i = 0; i < layout.grids.size(); ++i) {
        const VdbGridLayout& g = layout.grids[i];
        if (!g.treeChecked) continue;
        SCOPED_TRACE(path + ": grid " + entries[i].label());
        const openvdb::GridBase::Ptr grid = file.readGrid(uniqueReadName(entries[i]));
        const bool scalar = grid->isType<openvdb::FloatGrid>() || grid->isType<openvdb::DoubleGrid>();
        EXPECT_EQ(g.valuesDecoded, scalar);
        if (!scalar) continue;
        // OpenVDB's own decoding, summed here over its iterator of active values.
        std::uint64_t count = 0, nonFinite = 0;
        double lo = 0, hi = 0, sum = 0;
        auto add = [&](const auto& typed) {
            for (auto it = typed.cbeginValueOn(); it; ++it) {
                const double v = double(*it);
                const std::uint64_t n = it.getVoxelCount();
                if (!std::isfinite(v)) {
                    nonFinite += n;
                    continue;
                }
                lo = count ? std::min(lo, v) : v;
                hi = count ? std::max(hi, v) : v;
                sum += v * double(n);
                count += n;
            }
        };
        if (auto f = openvdb::gridConstPtrCast<openvdb::FloatGrid>(grid)) add(*f);
        else add(*openvdb::gridConstPtrCast<openvdb::DoubleGrid>(grid));
        EXPECT_EQ(g.values.count, count);
        EXPECT_EQ(g.values.nonFinite, nonFinite);
        if (count) {
            const double mean = sum / double(count);
            EXPECT_EQ(g.values.min, lo);
            EXPECT_EQ(g.values.max, hi);
            EXPECT_NEAR(g.values.mean(), mean, 1e-9 * std::max(1.0, std::abs(mean)));
        }
        ++compared;
    }
    return compared;
}

}  // namespace

TEST(FileInfo, DecodedValuesEqualOpenVdbStatisticsOnEveryRealFile) {
    if (!fs::is_directory(VDBMARCH_SHARED_VDB_DIR)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found";
    int grids = 0;
    for (const auto& e : fs::directory_iterator(VDBMARCH_SHARED_VDB_DIR))
        if (e.path().extension() == ".vdb") grids += valuesMatchOpenVdb(e.path().string());
    // Half-stored Blender and Houdini grids, a double grid, level sets, empty grids.
    EXPECT_GE(grids, 25);
}

TEST(FileInfo, DecodedValuesEqualOpenVdbForEveryCompressionTileAndHeader) {
    openvdb::initialize();
    auto varied = [](const std::string& name) {
        auto g = openvdb::FloatGrid::create(0.25f);
        g->setName(name);
        auto& t = g->tree();
        for (int i = 0; i < 40; ++i) t.setValue(Coord(i, 2 * i % 13, -i), 0.1f * float(i) - 1.5f);
        t.setValueOff(Coord(3, 3, 3), 7.0f);   // leaves with one, two and many inactive values
        t.setValueOff(Coord(4, 3, 3), -2.0f);
        t.setValueOff(Coord(200, 0, 0), 9.0f);
        t.setValue(Coord(5, 5, 5), std::numeric_limits<float>::quiet_NaN());
        t.setValue(Coord(6, 5, 5), std::numeric_limits<float>::infinity());
        t.addTile(1, Coord(512, 0, 0), 2.5f, true);        // 8³ voxels
        t.addTile(1, Coord(520, 0, 0), 3.5f, false);
        t.addTile(2, Coord(1024, 0, 0), 0.75f, true);      // 128³ voxels
        t.addTile(3, Coord(-8192, 0, 0), 0.125f, true);    // a root tile, 4096³ voxels
        for (int x = 0; x < 8; ++x)                        // a dense leaf, all values stored
            for (int y = 0; y < 8; ++y)
                for (int z = 0; z < 8; ++z) t.setValue(Coord(64 + x, 64 + y, 64 + z), float(x * y - z));
        return g;
    };
    auto half = varied("half");
    half->setSaveFloatAsHalf(true);
    auto dbl = openvdb::DoubleGrid::create(-1.0);
    dbl->setName("double");
    for (int i = 0; i < 300; ++i) dbl->tree().setValue(Coord(i * 3, i % 7, 0), 1e-3 * i * i);
    dbl->tree().addTile(1, Coord(0, 800, 0), 1e10, true);
    const openvdb::GridPtrVec grids{varied("float"), half, dbl, openvdb::FloatGrid::create()};
    const std::pair<const char*, std::uint32_t> codecs[] = {
        {"none", openvdb::io::COMPRESS_NONE},
        {"mask", openvdb::io::COMPRESS_ACTIVE_MASK},
        {"zip", openvdb::io::COMPRESS_ZIP},
        {"zip-mask", openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK},
        {"blosc", openvdb::io::COMPRESS_BLOSC},
        {"blosc-mask", openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK}};
    for (const auto& [name, codec] : codecs) {
        const std::string path = test::tempDir() + "/values-" + name + ".vdb";
        openvdb::io::File f(path);
        f.setCompression(codec);
        f.write(grids);
        f.close();
        EXPECT_EQ(valuesMatchOpenVdb(path), 4) << name;
    }
    // The NaN and the infinity are counted apart from the range.
    const std::string path = test::tempDir() + "/values-blosc-mask.vdb";
    const VdbLayout layout = readVdbLayout(path, true);
    const VdbGridLayout& g = layout.grids.at(0);
    EXPECT_EQ(g.values.nonFinite, 2u);
    EXPECT_EQ(g.values.max, 49.0);
}

TEST(FileInfo, AGridOpenVdbCannotReadIsListedAsUnreadableBesideTheOthers) {
    openvdb::initialize();
    auto density = test::makeBox(Coord(0), Coord(3), 0.5f);
    density->setName("density");
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    vel->tree().setValue(Coord(1), openvdb::Vec3s(1, 0, 0));
    const std::string path = writeGrids({density, vel}, "unregistered.vdb");
    // The vector grid's tree type renamed to one nobody registers, the length kept.
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    const std::size_t at = bytes.find("Tree_vec3s_5_4_3");
    ASSERT_NE(at, std::string::npos);
    bytes.replace(at, 16, "Tree_vec3q_5_4_3");
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;

    EXPECT_FALSE(reportsFromLayout(path, readVdbLayout(path, true))) << "an unknown tree is OpenVDB's to read";
    const std::vector<GridReport> reports = inspectWithOpenVdb(path);
    ASSERT_EQ(reports.size(), 2u);
    EXPECT_EQ(reports[0].entry.name, "density");
    EXPECT_TRUE(reports[0].unreadable.empty());
    EXPECT_EQ(reports[0].activeVoxels, 64u);
    ASSERT_TRUE(reports[0].values);
    EXPECT_EQ(reports[0].values->mean(), 0.5);
    EXPECT_EQ(reports[1].entry.name, "vel");
    EXPECT_NE(reports[1].unreadable.find("Tree_vec3q_5_4_3 is not one OpenVDB"), std::string::npos) << reports[1].unreadable;
}
