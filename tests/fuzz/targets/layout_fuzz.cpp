/// @file layout_fuzz.cpp
/// libFuzzer target for the VDB layout pre-read (volume/VdbLayout.cpp). Every input must
/// end as success or an Input error (anything else is a finding). An input the pre-read
/// accepts is then read by OpenVDB in this process, whose tree-reading templates are
/// compiled here with ASan/UBSan: a crash or sanitizer report there means the pre-read let
/// through something OpenVDB cannot survive. Build and run: scripts/fuzz.sh.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "vdbmarch/core/openvdb/Grids.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"

namespace {

const std::string& scratchPath() {
    static const std::string p = [] {
        const char* dir = std::getenv("TMPDIR");
        return std::string(dir && *dir ? dir : "/tmp") + "/vdbmarch-layout-fuzz-" + std::to_string(::getpid()) + ".vdb";
    }();
    return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // `info`'s own value decoder (zip, blosc, half) on the same bytes: refusals only.
    try {
        (void)vdbmarch::checkVdbBytes("fuzz.vdb", data, size, /*decodeValues=*/true);
    } catch (const vdbmarch::Error& e) {
        if (e.kind() != vdbmarch::ErrorKind::Input) std::abort();
    }
    vdbmarch::VdbLayout layout;
    try {
        layout = vdbmarch::checkVdbBytes("fuzz.vdb", data, size);
    } catch (const vdbmarch::Error& e) {
        if (e.kind() != vdbmarch::ErrorKind::Input) std::abort();
        return 0;
    }
    static bool init = (openvdb::initialize(), true);
    (void)init;
    {
        std::ofstream out(scratchPath(), std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        openvdb::io::File file(scratchPath());
        file.open(false);
        for (const auto& g : layout.grids) {
            if (!g.treeChecked) continue;  // point grids: left to the isolated reader
            auto grid = file.readGrid(g.uniqueName);
            (void)grid->activeVoxelCount();
        }
    } catch (const std::exception&) {
        // OpenVDB refusing the data is fine; only crashes count.
    }
    return 0;
}
