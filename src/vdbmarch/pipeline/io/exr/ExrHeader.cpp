#include "vdbmarch/pipeline/io/exr/ExrHeader.h"

#include <ImfChromaticitiesAttribute.h>
#include <ImfMatrixAttribute.h>
#include <ImfStringAttribute.h>

#include <ctime>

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

}  // namespace

Imf::Header vdbmarchHeader(const ExrWindow& w, Imf::Compression compression, const ExrMetadata& metadata) {
    // A crop or tile: the frame as display window, the pixels held as data window.
    Imf::Header header(Imath::Box2i({0, 0}, {w.fullWidth - 1, w.fullHeight - 1}),
                       Imath::Box2i({w.x, w.y}, {w.x + w.width - 1, w.y + w.height - 1}));
    header.compression() = compression;
    header.insert("Software", Imf::StringAttribute("vdbmarch " VDBMARCH_VERSION));
    header.insert("capDate", Imf::StringAttribute(captureDate()));
    header.insert("vdbmarch:scene", Imf::StringAttribute(metadata.sceneJson));
    if (metadata.emptyMedium) header.insert("vdbmarch:medium", Imf::StringAttribute("empty"));
    if (!metadata.layers.empty()) {
        std::string names;
        for (const auto& [name, meaning] : metadata.layers) {
            names += (names.empty() ? "" : " ") + name;
            header.insert("vdbmarch:layer." + name, Imf::StringAttribute(meaning));
        }
        header.insert("vdbmarch:layers", Imf::StringAttribute(names));
    }
    header.insert("worldToCamera", Imf::M44fAttribute(matrixOf(metadata.worldToCamera)));
    header.insert("worldToNDC", Imf::M44fAttribute(matrixOf(metadata.worldToNDC)));
    header.insert("chromaticities", Imf::ChromaticitiesAttribute(kRec709));
    return header;
}

}  // namespace vdbmarch
