#include "vdbmarch/volume/VdbFile.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>

#include <log4cplus/logger.h>
#include <openvdb/openvdb.h>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {

VdbFile openVdbFile(const std::string& path) {
    static std::once_flag once;
    std::call_once(once, [] {
        openvdb::initialize();
        // OpenVDB logs warnings to stdout, which would corrupt `info --json`; every
        // problem we care about surfaces as an exception or a check of our own.
        log4cplus::Logger::getInstance(LOG4CPLUS_TEXT("openvdb")).setLogLevel(log4cplus::OFF_LOG_LEVEL);
    });

    namespace fs = std::filesystem;
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (ec || !fs::exists(status)) throw inputError(fmt::format("{}: no such file", path));
    if (fs::is_directory(status)) throw inputError(fmt::format("{}: is a directory, not a .vdb file", path));
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw inputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
    }
    VdbFile vdb;
    vdb.path = path;
    vdb.layout = readVdbLayout(path);
    vdb.file = std::make_unique<openvdb::io::File>(path);
    try {
        // Delayed loading would keep the file mapped and defer errors into the render.
        vdb.file->open(/*delayLoad=*/false);
    } catch (const std::exception& e) {
        throw inputError(fmt::format("{}: not a readable VDB file ({})", path, singleLine(e.what())));
    }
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
    if (order.size() != sorted->size()) return *sorted;  // order unknown (stream-written file)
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

}  // namespace vdbmarch
