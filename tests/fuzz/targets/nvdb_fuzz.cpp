/// @file nvdb_fuzz.cpp
/// libFuzzer target for the NanoVDB reader (pipeline/io/nanovdb): every input must end as
/// success or an Input error. An input whose headers pass has each grid read, checked and
/// decoded into OpenVDB in this process under ASan/UBSan: a crash or a sanitizer report
/// means the checks let through a tree NanoVDB cannot walk. Build and run: scripts/fuzz.sh.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbGrids.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string path = [] {
        const char* dir = std::getenv("TMPDIR");
        return std::string(dir && *dir ? dir : "/tmp") + "/vdbmarch-nvdb-fuzz-" + std::to_string(::getpid()) + ".nvdb";
    }();
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
    try {
        const vdbmarch::NvdbLayout layout = vdbmarch::readNvdbLayout(path);
        for (std::size_t i = 0; i < layout.grids.size(); ++i)
            if (layout.grids[i].scalar()) (void)vdbmarch::readNvdbAsOpenVdb(path, layout, i);
    } catch (const vdbmarch::Error& e) {
        if (e.kind() != vdbmarch::ErrorKind::Input) std::abort();
    }
    return 0;
}
