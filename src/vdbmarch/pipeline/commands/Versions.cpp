#include "vdbmarch/pipeline/commands/Versions.h"

#include <fmt/format.h>
#include <tbb/version.h>

// Version headers only: the preview module links OCIO and OIIO, this binary does not.
#include <OpenColorIO/OpenColorABI.h>
#include <OpenImageIO/oiioversion.h>
#include <openvdb/version.h>

namespace vdbmarch {

std::string versionLine() {
    return fmt::format("vdbmarch {} (OpenVDB {}, OpenImageIO {}, OpenColorIO {}, oneTBB {})", VDBMARCH_VERSION,
                       OPENVDB_LIBRARY_VERSION_STRING, OIIO_VERSION_STRING, OCIO_VERSION,
                       TBB_VERSION_STRING);
}

}  // namespace vdbmarch
