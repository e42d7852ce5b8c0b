#include "vdbmarch/output/ExrWriter.h"

#include "vdbmarch/core/Error.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <memory>

namespace vdbmarch {
namespace {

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

void writeExr(const std::string& path, const Image& image, const ExrOptions& options,
              const ExrMetadata& metadata) {
    validateExrCompression(options.compression);
    if (image.width <= 0 || image.height <= 0 ||
        image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4) {
        throw Error(ErrorKind::Other, "cannot write '" + path + "': malformed " +
                                          std::to_string(image.width) + "x" +
                                          std::to_string(image.height) + " image");
    }

    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
    if (!out) throw outputError("cannot write '" + path + "': " + oneLine(OIIO::geterror()));

    OIIO::ImageSpec spec(image.width, image.height, 4,
                         options.half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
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
        const std::string message = oneLine(out->geterror());
        out->close();
        throw outputError("cannot write '" + path + "': " + message);
    }
    if (!out->close()) throw outputError("cannot write '" + path + "': " + oneLine(out->geterror()));
}

}  // namespace vdbmarch
