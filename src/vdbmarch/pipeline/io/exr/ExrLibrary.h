#pragma once
/// @file ExrLibrary.h
/// What the EXR writer, checker and merger share of OpenEXR: compression names, its
/// thread pool, and its messages made into vdbmarch's one-line form.
#include <ImfCompression.h>

#include <string>

namespace vdbmarch {

/// @brief OpenEXR's compression for one of exrCompressionNames(); usageError otherwise.
Imf::Compression exrCompressionOf(const std::string& name);

/// @brief The name exrCompressionNames() uses for `c` ("unknown" for none of them).
std::string exrCompressionName(Imf::Compression c);

/// @brief Sizes OpenEXR's (de)compression pool to the parallelism vdbmarch is allowed
/// (`--threads`, via TBB's global limit); bytes written do not depend on it.
void useExrThreads();

/// @brief OpenEXR's message on one line, naming `shownPath` where it names `path`.
std::string exrMessage(const std::string& what, const std::string& path, const std::string& shownPath);

}  // namespace vdbmarch
