#include "vdbmarch/app/Versions.h"

#include <fmt/format.h>
#include <tbb/version.h>

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/oiioversion.h>
#include <openvdb/version.h>

namespace vdbmarch {

std::string versionLine() {
    return fmt::format("vdbmarch {} (OpenVDB {}, OpenImageIO {}, OpenColorIO {}, oneTBB {})", VDBMARCH_VERSION,
                       OPENVDB_LIBRARY_VERSION_STRING, OIIO_VERSION_STRING, OCIO_NAMESPACE::GetVersion(),
                       TBB_VERSION_STRING);
}

}  // namespace vdbmarch
