#include "support/TestVolumes.h"

#include <sys/wait.h>
#include <unistd.h>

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

std::string writeVdb(const std::string& fileName, const openvdb::GridPtrVec& grids) {
    openvdb::initialize();
    const std::string path = (fs::path(tempDir()) / fileName).string();
    openvdb::io::File file(path);
    file.write(grids);
    file.close();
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
