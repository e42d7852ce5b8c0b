#include "vdbmarch/output/ExrWriter.h"

#include "vdbmarch/core/Error.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>

namespace vdbmarch {
namespace {

/// `s` with every `from` replaced by `to`: OIIO's messages name the file they were given.
std::string replaced(std::string s, const std::string& from, const std::string& to) {
    if (from.empty() || from == to) return s;
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

std::string oneLine(std::string s) {
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    std::string out;
    for (char c : s) {
        if (c == '\n') out += "; ";
        else out += c;
    }
    return out.empty() ? "unknown OpenImageIO error" : out;
}

// Linear Rec.709 / sRGB primaries with a D65 white: red, green, blue, white (x, y).
constexpr float kRec709Chromaticities[8] = {0.64f, 0.33f, 0.30f, 0.60f,
                                            0.15f, 0.06f, 0.3127f, 0.3290f};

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
    const auto clean = [&](const std::string& m) { return oneLine(replaced(m, path, shownPath)); };
    validateExrCompression(options.compression);
    if (image.width <= 0 || image.height <= 0 ||
        image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4) {
        throw Error(ErrorKind::Other, "cannot write '" + shownPath + "': malformed " +
                                          std::to_string(image.width) + "x" +
                                          std::to_string(image.height) + " image");
    }

    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
    if (!out) throw outputError("cannot write '" + shownPath + "': " + clean(OIIO::geterror()));

    OIIO::ImageSpec spec(image.width, image.height, 4,
                         options.half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    // A crop or tile: the frame as display window, the pixels held as data window.
    spec.x = image.x;
    spec.y = image.y;
    spec.full_x = 0;
    spec.full_y = 0;
    spec.full_width = image.fullWidth > 0 ? image.fullWidth : image.width;
    spec.full_height = image.fullHeight > 0 ? image.fullHeight : image.height;
    spec.channelnames = {"R", "G", "B", "A"};
    spec.alpha_channel = 3;
    spec.attribute("compression", options.compression);
    spec.attribute("Software", "vdbmarch " VDBMARCH_VERSION);
    spec.attribute("vdbmarch:scene", metadata.sceneJson);
    spec.attribute("vdbmarch:renderSeconds", static_cast<float>(metadata.renderSeconds));
    // OpenEXR's own names: OIIO's "worldtoscreen" would become a non-standard
    // worldToScreen, while these pass through unchanged as m44f attributes.
    spec.attribute("worldToCamera", OIIO::TypeMatrix44, metadata.worldToCamera.data());
    spec.attribute("worldToNDC", OIIO::TypeMatrix44, metadata.worldToNDC.data());
    spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8),
                   kRec709Chromaticities);
    spec.attribute("oiio:ColorSpace", "Linear");

    if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, image.rgba.data())) {
        const std::string message = clean(out->geterror());
        out->close();
        throw outputError("cannot write '" + shownPath + "': " + message);
    }
    if (!out->close()) throw outputError("cannot write '" + shownPath + "': " + clean(out->geterror()));
}

}  // namespace vdbmarch
