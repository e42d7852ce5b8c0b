#include "support/TestVolumes.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace vdbmarch::test {

namespace fs = std::filesystem;

std::string tempDir() {
    static const std::string dir = [] {
        std::string tmpl = (fs::temp_directory_path() / "vdbmarch-test-XXXXXX").string();
        if (!mkdtemp(tmpl.data())) std::abort();
        // Removed at exit by the process that made it (a forked child exits without it).
        static const pid_t owner = ::getpid();
        static std::string made = tmpl;
        std::atexit([] {
            std::error_code ec;
            if (::getpid() == owner) fs::remove_all(made, ec);
        });
        return tmpl;
    }();
    return dir;
}

openvdb::FloatGrid::Ptr makeBox(const openvdb::Coord& lo, const openvdb::Coord& hi, float value,
                                const std::string& name) {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName(name);
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto acc = grid->getAccessor();
    for (int x = lo.x(); x <= hi.x(); ++x)
        for (int y = lo.y(); y <= hi.y(); ++y)
            for (int z = lo.z(); z <= hi.z(); ++z) acc.setValueOn(openvdb::Coord(x, y, z), value);
    return grid;
}

openvdb::FloatGrid::Ptr sampleFunction(const openvdb::math::Transform::Ptr& xform, const openvdb::Vec3d& worldLo,
                                       const openvdb::Vec3d& worldHi, const std::function<float(const openvdb::Vec3d&)>& f) {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->setTransform(xform);
    openvdb::Vec3d lo(1e30), hi(-1e30);
    for (int c = 0; c < 8; ++c) {
        const openvdb::Vec3d w((c & 1) ? worldHi.x() : worldLo.x(), (c & 2) ? worldHi.y() : worldLo.y(),
                               (c & 4) ? worldHi.z() : worldLo.z());
        const openvdb::Vec3d i = xform->worldToIndex(w);
        lo = openvdb::math::minComponent(lo, i);
        hi = openvdb::math::maxComponent(hi, i);
    }
    auto acc = grid->getAccessor();
    for (int x = int(std::floor(lo.x())); x <= int(std::ceil(hi.x())); ++x)
        for (int y = int(std::floor(lo.y())); y <= int(std::ceil(hi.y())); ++y)
            for (int z = int(std::floor(lo.z())); z <= int(std::ceil(hi.z())); ++z) {
                const openvdb::Coord ijk(x, y, z);
                const float v = f(xform->indexToWorld(ijk));
                if (v > 0) acc.setValueOn(ijk, v);
            }
    return grid;
}

float blobDensity(const openvdb::Vec3d& p) {
    const double r2 = p.lengthSqr();
    if (r2 >= 1) return 0.0f;
    return float((1 - r2) * (1 - r2) * (0.6 + 0.4 * std::sin(3 * p.x()) * std::cos(2 * p.y())));
}

std::string writeVdb(const std::string& fileName, const openvdb::GridPtrVec& grids) {
    openvdb::initialize();
    const std::string path = (fs::path(tempDir()) / fileName).string();
    openvdb::io::File file(path);
    file.write(grids);
    file.close();
    return path;
}

std::string writeNvdb(const std::string& fileName, const openvdb::GridPtrVec& grids, const std::string& flags) {
    const std::string vdb = writeVdb(fileName + ".vdb", grids);
    const std::string path = (fs::path(tempDir()) / fileName).string();
    const std::string cmd = "nanovdb_convert -f -s all " + flags + " '" + vdb + "' '" + path + "' >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return path;
}

LoadedVolume loadThroughFile(const openvdb::FloatGrid::Ptr& grid, const std::string& fileName, Interpolation interp) {
    return loadVolume(writeVdb(fileName, {grid}), "", interp);
}

std::string sharedVdb(const std::string& name) { return std::string(VDBMARCH_SHARED_VDB_DIR) + "/" + name; }

namespace {
std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
}  // namespace

int runCli(const std::string& args, std::string* out, std::string* err) {
    static int counter = 0;
    const std::string base = tempDir() + "/cli" + std::to_string(getpid()) + "-" + std::to_string(counter++);
    const std::string cmd = std::string("'") + VDBMARCH_BINARY + "' " + args + " >" + base + ".out 2>" + base + ".err";
    const int status = std::system(cmd.c_str());
    if (out) *out = slurp(base + ".out");
    if (err) *err = slurp(base + ".err");
    std::remove((base + ".out").c_str());
    std::remove((base + ".err").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<std::string> filesContaining(const std::string& dir, const std::string& needle) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(needle) != std::string::npos) found.push_back(e.path().string());
    return found;
}

}  // namespace vdbmarch::test
