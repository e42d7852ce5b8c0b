#include "vdbmarch/volume/VdbFile.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include <openvdb/openvdb.h>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {

namespace {
std::string oneLine(std::string s) {
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}
}  // namespace

std::unique_ptr<openvdb::io::File> openVdbFile(const std::string& path) {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });

    namespace fs = std::filesystem;
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) throw inputError(fmt::format("{}: no such file", path));
    if (fs::is_directory(status)) throw inputError(fmt::format("{}: is a directory, not a .vdb file", path));
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw inputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
    }
    auto file = std::make_unique<openvdb::io::File>(path);
    try {
        // Delayed loading would keep the file mapped and defer errors into the render.
        file->open(/*delayLoad=*/false);
    } catch (const std::exception& e) {
        throw inputError(fmt::format("{}: not a readable VDB file ({})", path, oneLine(e.what())));
    }
    return file;
}

openvdb::GridPtrVecPtr readAllMetadata(openvdb::io::File& file, const std::string& path) {
    try {
        return file.readAllGridMetadata();
    } catch (const std::exception& e) {
        throw inputError(fmt::format("{}: corrupt grid metadata ({})", path, oneLine(e.what())));
    }
}

}  // namespace vdbmarch
