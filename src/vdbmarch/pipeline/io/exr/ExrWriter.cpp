#include "vdbmarch/pipeline/io/exr/ExrWriter.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/exr/ExrHeader.h"
#include "vdbmarch/pipeline/io/exr/ExrLibrary.h"

#include <ImfChannelList.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <Imath/half.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <thread>

namespace vdbmarch {
namespace {

Imf::Header headerFor(const Image& image, const ExrOptions& options, const ExrMetadata& metadata) {
    Imf::Header header = vdbmarchHeader({image.x, image.y, image.width, image.height,
                                         image.fullWidth > 0 ? image.fullWidth : image.width,
                                         image.fullHeight > 0 ? image.fullHeight : image.height},
                                        exrCompressionOf(options.compression), metadata);
    for (const std::string& c : image.channels)
        header.channels().insert(c, Imf::Channel(isHalfChannel(c, options) ? Imf::HALF : Imf::FLOAT));
    header.insert("vdbmarch:renderSeconds", Imf::FloatAttribute(static_cast<float>(metadata.renderSeconds)));
    return header;
}

/// Every channel of `rows` rows from row `y0` (window-relative) as slices, float straight
/// from the film, half through `scratch` (Imath's round-to-nearest-even).
Imf::FrameBuffer bandOf(const Image& image, const ExrOptions& options, int y0, int rows,
                        std::vector<Imath::half>& scratch) {
    Imf::FrameBuffer fb;
    const std::size_t w = std::size_t(image.width), n = image.channels.size();
    // OpenEXR addresses a slice by absolute pixel (x, y): shift the base to the band.
    const std::ptrdiff_t origin = (std::ptrdiff_t(image.y + y0) * std::ptrdiff_t(w) + image.x) * std::ptrdiff_t(n);
    const float* band = image.values.data() + std::size_t(y0) * w * n;
    if (options.half) {
        scratch.resize(std::size_t(rows) * w * n);
        for (std::size_t i = 0; i < scratch.size(); ++i) scratch[i] = Imath::half(band[i]);
    }
    for (std::size_t c = 0; c < n; ++c) {
        if (isHalfChannel(image.channels[c], options))
            fb.insert(image.channels[c], Imf::Slice(Imf::HALF, (char*)(scratch.data() + c - origin),
                                                    n * sizeof(Imath::half), n * sizeof(Imath::half) * w));
        else
            fb.insert(image.channels[c], Imf::Slice(Imf::FLOAT, (char*)(band + c - origin), n * sizeof(float),
                                                    n * sizeof(float) * w));
    }
    return fb;
}

}  // namespace

const std::vector<std::string>& exrCompressionNames() {
    static const std::vector<std::string> names = {"none", "rle",   "zips", "zip", "piz",
                                                   "pxr24", "b44", "b44a", "dwaa", "dwab"};
    return names;
}

void validateExrCompression(const std::string& name) {
    const auto& names = exrCompressionNames();
    if (std::find(names.begin(), names.end(), name) != names.end()) return;
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw usageError("unknown EXR compression '" + name + "'; expected one of: " + list);
}

bool hasExrExtension(const std::string& path) {
    const std::string ext = std::filesystem::path(path).extension().string();
    return ext.size() == 4 && ext[0] == '.' && std::tolower(static_cast<unsigned char>(ext[1])) == 'e' &&
           std::tolower(static_cast<unsigned char>(ext[2])) == 'x' &&
           std::tolower(static_cast<unsigned char>(ext[3])) == 'r';
}

bool isHalfChannel(const std::string& name, const ExrOptions& options) { return options.half && name != "Z"; }

std::uint64_t exrWriteBytes(int width, int height, const ExrOptions& options, int channels) {
    return std::uint64_t(std::max(width, 0)) * std::uint64_t(std::max(height, 0)) * std::uint64_t(std::max(channels, 0)) *
           (options.half ? 2 : 4);
}

void writeExr(const std::string& path, const Image& image, const ExrOptions& options,
              const ExrMetadata& metadata, const std::string& shownPathArg) {
    const std::string& shownPath = shownPathArg.empty() ? path : shownPathArg;
    validateExrCompression(options.compression);
    if (!image.wellFormed()) {
        throw Error(ErrorKind::Other, "cannot write '" + shownPath + "': malformed " +
                                          std::to_string(image.width) + "x" +
                                          std::to_string(image.height) + " image");
    }
    useExrThreads();
    try {
        Imf::OutputFile file(path.c_str(), headerFor(image, options, metadata));
        // Bands of rows: a half file needs a converted copy of one band, not of the frame.
        constexpr int kBand = 256;
        std::vector<Imath::half> scratch;
        for (int y0 = 0; y0 < image.height; y0 += kBand) {
            const int rows = std::min(kBand, image.height - y0);
            file.setFrameBuffer(bandOf(image, options, y0, rows, scratch));
            file.writePixels(rows);
        }
    } catch (const std::exception& e) {
        throw outputError("cannot write '" + shownPath + "': " + exrMessage(e.what(), path, shownPath));
    }
}

}  // namespace vdbmarch
