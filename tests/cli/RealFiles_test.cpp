/// @file RealFiles_test.cpp
/// The real-world files of ../shared/data/vdb (PROVENANCE.md) through the real binary:
/// the renderable ones give a valid EXR whose header names the grid that was rendered
/// and whose default camera frames that grid's M (model.md §1, §4); the others are refused
/// with exit 3 and a message naming why. Renders are 48x32.
#include <gtest/gtest.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfRgbaFile.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>
#include "vdbmarch/core/openvdb/Grids.h"

#include "cli/CliTestSupport.h"
#include "support/TestVolumes.h"
#include "support/SharedData.h"

namespace {

using namespace vdbmarch;
using test::CliScratch;
using test::q;
namespace fs = std::filesystem;

using test::contains;

#define REQUIRE_SHARED_FILE(path)                                                                          \
    do {                                                                                                   \
        if (!fs::is_directory(VDBMARCH_SHARED_VDB_DIR))                                                    \
            VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found: " << VDBMARCH_SHARED_VDB_DIR;                   \
        if (!fs::exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data file not found: " << (path);                   \
    } while (0)

/// model.md §4's default camera for one grid, computed here with OpenVDB alone.
struct DefaultView {
    openvdb::Vec3d lookat, eye;
    double diagonal = 0;
};

DefaultView defaultView(const std::string& path, const std::string& openvdbName, int width, int height) {
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open(false);
    const openvdb::GridBase::Ptr grid = file.readGrid(openvdbName);
    const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
    // M = [a − 1, b + 1] in index space; B = world AABB of its 8 corners.
    const openvdb::Vec3d lo = box.min().asVec3d() - 1.0, hi = box.max().asVec3d() + 1.0;
    openvdb::Vec3d wlo(1e300), whi(-1e300);
    for (int c = 0; c < 8; ++c) {
        const openvdb::Vec3d p((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
        const openvdb::Vec3d w = grid->indexToWorld(p);
        wlo = openvdb::math::minComponent(wlo, w);
        whi = openvdb::math::maxComponent(whi, w);
    }
    DefaultView v;
    v.lookat = (wlo + whi) * 0.5;
    v.diagonal = (whi - wlo).length();
    // model.md §4 rev 3, up (0, 1, 0): from +z, the nearest distance that keeps every
    // corner inside the central 90 % of the frame (right = x, up = y).
    const double tanX = std::tan(20.0 * M_PI / 180.0), tanY = tanX * double(height) / double(width);
    const openvdb::Vec3d half = (whi - wlo) * 0.5;
    const double d = half.z() + std::max(half.x() / (0.9 * tanX), half.y() / (0.9 * tanY));
    v.eye = v.lookat + openvdb::Vec3d(0, 0, d);
    return v;
}

struct RenderCase {
    const char* file;
    const char* gridFlag;     ///< "" = default choice
    const char* sceneGrid;    ///< what the EXR's vdbmarch:scene must say
    const char* openvdbName;  ///< the same grid for OpenVDB's File::readGrid
};

void PrintTo(const RenderCase& c, std::ostream* os) { *os << c.file << " --grid '" << c.gridFlag << "'"; }

class RealFileRenders : public ::testing::TestWithParam<RenderCase> {};

TEST_P(RealFileRenders, ToAValidExrOfTheRightGrid) {
    const RenderCase& c = GetParam();
    const std::string path = test::sharedVdb(c.file);
    REQUIRE_SHARED_FILE(path);
    CliScratch dir;
    const std::string exr = dir.file("out.exr");
    std::string args = "render " + q(path) + " -o " + q(exr) + " --res 48x32";
    if (*c.gridFlag) args += std::string(" --grid ") + q(c.gridFlag);
    std::string out, err;
    ASSERT_EQ(test::runCli(args, &out, &err), 0) << err;
    EXPECT_FALSE(contains(err, "error")) << err;
    // The Blender cache holds fire and colour the default render leaves unused: one line
    // says how to use them.
    const bool blender = std::string(c.file).rfind("blender", 0) == 0;
    EXPECT_EQ(contains(err, "the file has fire or colour grids too: add --emission-grid emission --temperature-grid "
                            "temperature --color-grid color_r,color_g,color_b"),
              blender)
        << err;
    EXPECT_TRUE(test::filesContaining(dir.path(), ".vdbmarch-tmp").empty());

    auto in = OIIO::ImageInput::open(exr);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec spec = in->spec();
    ASSERT_EQ(spec.width, 48);
    ASSERT_EQ(spec.height, 32);
    ASSERT_EQ(spec.nchannels, 4);
    EXPECT_EQ(spec.channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
    std::vector<float> px(std::size_t(48) * 32 * 4);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data()));
    in->close();
    float maxA = 0, maxRgb = 0;
    for (std::size_t i = 0; i < px.size(); i += 4) {
        for (int k = 0; k < 4; ++k) ASSERT_TRUE(std::isfinite(px[i + k])) << "pixel " << i / 4;
        for (int k = 0; k < 3; ++k) EXPECT_GE(px[i + k], 0.0f) << "pixel " << i / 4;
        EXPECT_GE(px[i + 3], 0.0f);
        EXPECT_LE(px[i + 3], 1.0f + 1e-6f);  // A = 1 − T, T ∈ [0, 1]; float rounding only
        maxA = std::max(maxA, px[i + 3]);
        maxRgb = std::max({maxRgb, px[i], px[i + 1], px[i + 2]});
    }
    EXPECT_GT(maxA, 0.01f) << "the default camera should see the medium";
    EXPECT_GT(maxRgb, 0.0f);

    // The header's resolved scene names the grid and places the default camera on it.
    const std::string software = spec.get_string_attribute("Software");  // std::string: OIIO's string_view::rfind differs
    EXPECT_EQ(software.rfind("vdbmarch", 0), 0u) << software;
    const std::string sceneText = spec.get_string_attribute("vdbmarch:scene");
    ASSERT_FALSE(sceneText.empty());
    const nlohmann::json scene = nlohmann::json::parse(sceneText);
    EXPECT_EQ(scene.at("grid"), c.sceneGrid);
    EXPECT_EQ(scene.at("vdb"), fs::absolute(path).lexically_normal().string());
    EXPECT_EQ(scene.at("camera").at("width"), 48);
    EXPECT_EQ(scene.at("camera").at("height"), 32);
    const DefaultView v = defaultView(path, c.openvdbName, 48, 32);
    const double tol = 1e-9 * v.diagonal;  // double arithmetic on the same affine map
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(scene.at("camera").at("lookat")[k].get<double>(), v.lookat[k], tol) << "lookat " << k;
        EXPECT_NEAR(scene.at("camera").at("eye")[k].get<double>(), v.eye[k], 1e-9 * v.eye.length()) << "eye " << k;
    }
}

const RenderCase kRenderCases[] = {
    {"blender_mantaflow_smoke_lib8_24grids_0001.vdb", "", "density", "density"},
    {"openvdb_sample_smoke1_houdini_lib1.1.vdb", "", "density", "density"},
    {"houdini15_fog_sphere_filever223.vdb", "", "density", "density"},
    {"houdini20.5_three_grids_same_name_density.vdb", "", "density[0]", "density[0]"},
    {"houdini20.5_three_grids_same_name_density.vdb", "density[1]", "density[1]", "density[1]"},
    {"houdini20.5_three_grids_same_name_density.vdb", "density[2]", "density[2]", "density[2]"},
    {"openvdb7_double_precision_dense_smoke.vdb", "", "density", "density"},
};

INSTANTIATE_TEST_SUITE_P(
    Shared, RealFileRenders, ::testing::ValuesIn(kRenderCases),
    [](const ::testing::TestParamInfo<RenderCase>& i) {
        std::string n = std::to_string(i.index) + "_" + std::string(i.param.file).substr(0, 12);
        for (char& ch : n)
            if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
        return n;
    });

TEST(RealFiles, HoudiniDensityGridsAreTheOnesTheProvenanceDescribes) {
    // Independent of the camera maths above: PROVENANCE.md's translations put the centres
    // of density[0], [1], [2] at x = 4, 2 and 0 (voxel 0.1 stored as float: 1e-6 slack).
    const std::string path = test::sharedVdb("houdini20.5_three_grids_same_name_density.vdb");
    REQUIRE_SHARED_FILE(path);
    CliScratch dir;
    const double wantX[] = {4.0, 2.0, 0.0};
    for (int n = 0; n < 3; ++n) {
        const std::string exr = dir.file("d" + std::to_string(n) + ".exr");
        std::string err;
        ASSERT_EQ(test::runCli("render " + q(path) + " -o " + q(exr) + " --res 16x12 --grid 'density[" +
                                   std::to_string(n) + "]'",
                               nullptr, &err),
                  0)
            << err;
        auto in = OIIO::ImageInput::open(exr);
        ASSERT_TRUE(in);
        const nlohmann::json scene = nlohmann::json::parse(in->spec().get_string_attribute("vdbmarch:scene"));
        in->close();
        EXPECT_NEAR(scene.at("camera").at("lookat")[0].get<double>(), wantX[n], 1e-6) << n;
    }
}

struct RefusalCase {
    const char* file;
    const char* gridFlag;
    const char* mentions;
};

void PrintTo(const RefusalCase& c, std::ostream* os) { *os << c.file << " --grid '" << c.gridFlag << "'"; }

class RealFileRefusals : public ::testing::TestWithParam<RefusalCase> {};

TEST_P(RealFileRefusals, ExitThreeNamingWhy) {
    const RefusalCase& c = GetParam();
    const std::string path = test::sharedVdb(c.file);
    REQUIRE_SHARED_FILE(path);
    CliScratch dir;
    std::string args = "render " + q(path) + " -o " + q(dir.file("out.exr")) + " --res 48x32";
    if (*c.gridFlag) args += std::string(" --grid ") + q(c.gridFlag);
    // Guarded: a regression that trusted file_bbox metadata would try to allocate petabytes.
    const test::CliRun r = test::runGuarded(args, 60);
    EXPECT_EQ(r.code, 3) << r.err;
    EXPECT_TRUE(test::isOneErrorLine(r.err));
    EXPECT_TRUE(contains(r.err, c.mentions)) << r.err;
    EXPECT_TRUE(contains(r.err, c.file)) << r.err;  // the path is printed normalised, so look for the name
    EXPECT_LT(r.seconds, 20.0) << "refusing a file must not take long";  // ~0.2 s today
    EXPECT_TRUE(test::leftNothingIn(dir.path()));
}

const RefusalCase kRefusalCases[] = {
    {"openvdb_sample_cube_levelset_lib1.1.vdb", "", "--levelset fog"},
    {"openvdb_sample_cube_levelset_lib1.1.vdb", "ls_cube", "--levelset fog"},
    {"zeno_levelset_sphere_unnamed_grid.vdb", "", "--levelset fog"},
    {"houdini18.5_velocity_vec3s_dense.vdb", "", "no scalar grid"},
    {"houdini18.5_velocity_vec3s_dense.vdb", "vel", "vec3s"},
    {"houdini16.5_Cd_vec3s_nonzero_background.vdb", "", "no scalar grid"},
    {"blender_mantaflow_smoke_lib8_24grids_0001.vdb", "flags", "int32"},
    {"blender_mantaflow_smoke_lib8_24grids_0001.vdb", "velocity", "vec3s"},
    {"blender_mantaflow_smoke_lib8_24grids_0001.vdb", "phi_obstacle", "level set"},
    {"blender_mantaflow_smoke_lib8_24grids_0001.vdb", "smoke", "density (float as half, fog volume)"},
    {"houdini20.5_three_grids_same_name_density.vdb", "density[3]", "density[2]"},
};

INSTANTIATE_TEST_SUITE_P(
    Shared, RealFileRefusals, ::testing::ValuesIn(kRefusalCases),
    [](const ::testing::TestParamInfo<RefusalCase>& i) {
        std::string n = std::to_string(i.index) + "_" + std::string(i.param.file).substr(0, 12);
        for (char& ch : n)
            if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
        return n;
    });

// Every shared file is rendered or refused above, or rendered as empty below (the bbox
// bomb): a file added to ../shared/data/vdb fails here until a case names it.
TEST(RealFiles, EverySharedFileHasACase) {
    if (test::sharedVdbNames().empty()) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found";
    std::vector<std::string> used = {"crafted_oiio_bad_bbox_bomb_lib13.vdb"};  // EmptyGridsRenderAsTheBackground
    for (const RenderCase& c : kRenderCases) used.push_back(c.file);
    for (const RefusalCase& c : kRefusalCases) used.push_back(c.file);
    std::sort(used.begin(), used.end());
    used.erase(std::unique(used.begin(), used.end()), used.end());
    EXPECT_TRUE(test::accountsForEverySharedFile(used, {}));
}

// model.md §1 rev 3: an empty density grid renders as the background, with a warning
// naming it, exit 0 — even where bounding-box metadata claims a huge box (the bomb).
TEST(RealFiles, EmptyGridsRenderAsTheBackground) {
    struct Case {
        const char* file;
        const char* grid;
        const char* label;
    };
    for (const Case c : {Case{"crafted_oiio_bad_bbox_bomb_lib13.vdb", "", "bomb"},
                         Case{"crafted_oiio_bad_bbox_bomb_lib13.vdb", "bomb", "bomb"},
                         Case{"blender_mantaflow_smoke_lib8_24grids_0001.vdb", "flame", "flame"}}) {
        const std::string path = test::sharedVdb(c.file);
        REQUIRE_SHARED_FILE(path);
        for (const std::string background : {"", "0.25,0.5,2"}) {
            SCOPED_TRACE(std::string(c.file) + " --grid '" + c.grid + "' --background '" + background + "'");
            CliScratch dir;
            std::string args = "render " + q(path) + " -o " + q(dir.file("out.exr")) + " --res 24x16";
            if (*c.grid) args += std::string(" --grid ") + c.grid;
            if (!background.empty()) args += " --background " + background;
            const test::CliRun r = test::runGuarded(args, 60);
            ASSERT_EQ(r.code, 0) << r.err;
            EXPECT_LT(r.seconds, 20.0);
            EXPECT_TRUE(contains(r.err, std::string("warning: grid '") + c.label + "' is empty")) << r.err;
            EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
            // Read back by OpenEXR itself: every pixel T(0,∞) · background, A = 0 or 1 (model.md §5).
            Imf::RgbaInputFile exr(dir.file("out.exr").c_str());
            const Imath::Box2i dw = exr.dataWindow();
            const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
            ASSERT_EQ(w, 24);
            ASSERT_EQ(h, 16);
            std::vector<Imf::Rgba> px(std::size_t(w) * h);
            exr.setFrameBuffer(px.data() - dw.min.x - std::size_t(dw.min.y) * w, 1, std::size_t(w));
            exr.readPixels(dw.min.y, dw.max.y);
            const float bg[3] = {background.empty() ? 0.f : 0.25f, background.empty() ? 0.f : 0.5f,
                                 background.empty() ? 0.f : 2.f};
            for (const Imf::Rgba& p : px) {
                ASSERT_EQ(float(p.r), bg[0]);
                ASSERT_EQ(float(p.g), bg[1]);
                ASSERT_EQ(float(p.b), bg[2]);
                ASSERT_EQ(float(p.a), background.empty() ? 0.f : 1.f);
            }
            EXPECT_NE(exr.header().findTypedAttribute<Imf::StringAttribute>("vdbmarch:medium"), nullptr);
        }
    }
}

// model.md §8: the two shared level sets render as fog with --levelset fog: an opaque
// core (a solid cube or sphere once converted) in the middle of the frame, empty corners.
TEST(RealFiles, LevelSetsRenderAsFog) {
    for (const char* file : {"openvdb_sample_cube_levelset_lib1.1.vdb", "zeno_levelset_sphere_unnamed_grid.vdb"}) {
        SCOPED_TRACE(file);
        const std::string path = test::sharedVdb(file);
        REQUIRE_SHARED_FILE(path);
        CliScratch dir;
        const test::CliRun r = test::runGuarded("render " + q(path) + " -o " + q(dir.file("out.exr")) +
                                                    " --res 48x32 --levelset fog --sigma-s 50",
                                                60);
        ASSERT_EQ(r.code, 0) << r.err;
        Imf::RgbaInputFile exr(dir.file("out.exr").c_str());
        const Imath::Box2i dw = exr.dataWindow();
        std::vector<Imf::Rgba> px(48 * 32);
        exr.setFrameBuffer(px.data() - dw.min.x - std::size_t(dw.min.y) * 48, 1, 48);
        exr.readPixels(dw.min.y, dw.max.y);
        EXPECT_GT(float(px[16 * 48 + 24].a), 0.99f) << "the centre sees the solid interior";
        EXPECT_EQ(float(px[0].a), 0.f) << "a corner sees nothing";
        const std::string scene = exr.header().typedAttribute<Imf::StringAttribute>("vdbmarch:scene").value();
        EXPECT_TRUE(contains(scene, "\"levelset\": \"fog\"")) << scene;
    }
}

TEST(RealFiles, BboxBombInfoSaysEmptyQuickly) {
    const std::string path = test::sharedVdb("crafted_oiio_bad_bbox_bomb_lib13.vdb");
    REQUIRE_SHARED_FILE(path);
    const test::CliRun r = test::runGuarded("info --json " + q(path), 60);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_LT(r.seconds, 20.0);
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j.at("grids").size(), 1u);
    EXPECT_EQ(j.at("grids")[0].at("name"), "bomb");
    EXPECT_EQ(j.at("grids")[0].at("empty"), true);
    EXPECT_EQ(j.at("grids")[0].at("active_voxels"), 0);
}

}  // namespace
