#include "vdbmarch/pipeline/io/exr/ExrWriter.h"

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/exr/ExrLibrary.h"

#include <ImfChannelList.h>
#include <ImfChromaticitiesAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMatrixAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <Imath/half.h>

#include <algorithm>
#include <cctype>
#include <ctime>
#include <filesystem>
#include <thread>

namespace vdbmarch {
namespace {

// Linear Rec.709 / sRGB primaries with a D65 white.
const Imf::Chromaticities kRec709{{0.64f, 0.33f}, {0.30f, 0.60f}, {0.15f, 0.06f}, {0.3127f, 0.3290f}};

/// OpenEXR's standard capture date, "YYYY:MM:DD HH:MM:SS" in local time (what OIIO's
/// DateTime becomes).
std::string captureDate() {
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    char text[32] = {};
    if (!localtime_r(&now, &local) || std::strftime(text, sizeof text, "%Y:%m:%d %H:%M:%S", &local) == 0) return "";
    return text;
}

Imath::M44f matrixOf(const std::array<float, 16>& m) {
    return Imath::M44f(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8], m[9], m[10], m[11], m[12], m[13],
                       m[14], m[15]);
}

Imf::Header headerFor(const Image& image, const ExrOptions& options, const ExrMetadata& metadata) {
    const int fullW = image.fullWidth > 0 ? image.fullWidth : image.width;
    const int fullH = image.fullHeight > 0 ? image.fullHeight : image.height;
    // A crop or tile: the frame as display window, the pixels held as data window.
    Imf::Header header(Imath::Box2i({0, 0}, {fullW - 1, fullH - 1}),
                       Imath::Box2i({image.x, image.y}, {image.x + image.width - 1, image.y + image.height - 1}));
    header.compression() = exrCompressionOf(options.compression);
    const Imf::PixelType type = options.half ? Imf::HALF : Imf::FLOAT;
    for (const std::string& c : image.channels) header.channels().insert(c, Imf::Channel(type));
    header.insert("Software", Imf::StringAttribute("vdbmarch " VDBMARCH_VERSION));
    header.insert("capDate", Imf::StringAttribute(captureDate()));
    header.insert("vdbmarch:scene", Imf::StringAttribute(metadata.sceneJson));
    header.insert("vdbmarch:renderSeconds", Imf::FloatAttribute(static_cast<float>(metadata.renderSeconds)));
    if (metadata.emptyMedium) header.insert("vdbmarch:medium", Imf::StringAttribute("empty"));
    header.insert("worldToCamera", Imf::M44fAttribute(matrixOf(metadata.worldToCamera)));
    header.insert("worldToNDC", Imf::M44fAttribute(matrixOf(metadata.worldToNDC)));
    header.insert("chromaticities", Imf::ChromaticitiesAttribute(kRec709));
    return header;
}

/// Every channel of `rows` rows from row `y0` (window-relative) as slices, float straight
/// from the film, half through `scratch` (Imath's round-to-nearest-even).
Imf::FrameBuffer bandOf(const Image& image, bool half, int y0, int rows, std::vector<Imath::half>& scratch) {
    Imf::FrameBuffer fb;
    const std::size_t w = std::size_t(image.width), n = image.channels.size();
    // OpenEXR addresses a slice by absolute pixel (x, y): shift the base to the band.
    const std::ptrdiff_t origin = (std::ptrdiff_t(image.y + y0) * std::ptrdiff_t(w) + image.x) * std::ptrdiff_t(n);
    const float* band = image.values.data() + std::size_t(y0) * w * n;
    if (!half) {
        for (std::size_t c = 0; c < n; ++c)
            fb.insert(image.channels[c], Imf::Slice(Imf::FLOAT, (char*)(band + c - origin), n * sizeof(float),
                                                    n * sizeof(float) * w));
        return fb;
    }
    scratch.resize(std::size_t(rows) * w * n);
    for (std::size_t i = 0; i < scratch.size(); ++i) scratch[i] = Imath::half(band[i]);
    for (std::size_t c = 0; c < n; ++c)
        fb.insert(image.channels[c], Imf::Slice(Imf::HALF, (char*)(scratch.data() + c - origin),
                                                n * sizeof(Imath::half), n * sizeof(Imath::half) * w));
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

std::uint64_t exrWriteBytes(int width, int height, const ExrOptions& options) {
    return std::uint64_t(std::max(width, 0)) * std::uint64_t(std::max(height, 0)) * 4 * (options.half ? 2 : 4);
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
            file.setFrameBuffer(bandOf(image, options.half, y0, rows, scratch));
            file.writePixels(rows);
        }
    } catch (const std::exception& e) {
        throw outputError("cannot write '" + shownPath + "': " + exrMessage(e.what(), path, shownPath));
    }
}

}  // namespace vdbmarch
