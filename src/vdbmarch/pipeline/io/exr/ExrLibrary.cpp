#include "vdbmarch/pipeline/io/exr/ExrLibrary.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/exr/ExrWriter.h"

#include <ImfThreading.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <utility>

namespace vdbmarch {
namespace {

// In exrCompressionNames()' order.
constexpr std::array<Imf::Compression, 10> kCompressions = {
    Imf::NO_COMPRESSION,  Imf::RLE_COMPRESSION, Imf::ZIPS_COMPRESSION,  Imf::ZIP_COMPRESSION,
    Imf::PIZ_COMPRESSION, Imf::PXR24_COMPRESSION, Imf::B44_COMPRESSION, Imf::B44A_COMPRESSION,
    Imf::DWAA_COMPRESSION, Imf::DWAB_COMPRESSION};

}  // namespace

Imf::Compression exrCompressionOf(const std::string& name) {
    validateExrCompression(name);
    const auto& names = exrCompressionNames();
    return kCompressions[std::size_t(std::find(names.begin(), names.end(), name) - names.begin())];
}

std::string exrCompressionName(Imf::Compression c) {
    const auto at = std::find(kCompressions.begin(), kCompressions.end(), c);
    return at == kCompressions.end() ? "unknown" : exrCompressionNames()[std::size_t(at - kCompressions.begin())];
}

void useExrThreads() {
    const int threads = int(std::min<std::size_t>(
        64, tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
    if (Imf::globalThreadCount() != threads) Imf::setGlobalThreadCount(threads);
}

std::string exrMessage(const std::string& what, const std::string& path, const std::string& shownPath) {
    std::string s = what;
    if (!path.empty() && path != shownPath)
        for (std::size_t at = s.find(path); at != std::string::npos; at = s.find(path, at + shownPath.size()))
            s.replace(at, path.size(), shownPath);
    s = singleLine(s);
    return s.empty() ? "unknown OpenEXR error" : s;
}

}  // namespace vdbmarch
