#include "vdbmarch/output/Preview.h"

#include "vdbmarch/core/Error.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <vector>

namespace OCIO = OCIO_NAMESPACE;

namespace vdbmarch {
namespace {

std::string oneLine(const std::string& s) {
    std::string out;
    for (char c : s) out += (c == '\n' || c == '\r') ? ' ' : c;
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out;
}

// OCIO 2.1 prints its own warnings unless told otherwise; the library must stay silent.
void silenceOcio() {
    static const bool once = [] {
        OCIO::SetLoggingFunction([](const char*) {});
        return true;
    }();
    (void)once;
}

std::string configSource() {
    const char* env = std::getenv("OCIO");
    return (env && *env) ? std::string(env) : std::string(VDBMARCH_DEFAULT_OCIO_CONFIG);
}

OCIO::ConstConfigRcPtr loadConfig(const std::string& path) {
    silenceOcio();
    try {
        return OCIO::Config::CreateFromFile(path.c_str());
    } catch (const OCIO::Exception& e) {
        throw Error(ErrorKind::Other,
                    "cannot load OCIO config '" + path + "': " + oneLine(e.what()));
    }
}

std::uint8_t quantise(float v) {
    if (!(v > 0.0f)) return 0;  // also maps NaN to black
    if (v >= 1.0f) return 255;
    return static_cast<std::uint8_t>(std::lround(v * 255.0f));
}

/// `s` with every `from` replaced by `to`: OIIO's messages name the file they were given.
std::string replaced(std::string s, const std::string& from, const std::string& to) {
    if (from.empty() || from == to) return s;
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
    return s;
}

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

}  // namespace

const std::vector<std::string>& previewExtensions() {
    static const std::vector<std::string> supported = [] {
        std::vector<std::string> out;
        for (const char* ext : {".png", ".jpg", ".jpeg", ".tif", ".tiff"})
            if (OIIO::ImageOutput::create(std::string("preview") + ext)) out.push_back(ext);
        OIIO::geterror();  // clear what a missing plugin left
        return out;
    }();
    return supported;
}

bool hasPreviewExtension(const std::string& path) {
    const auto& exts = previewExtensions();
    return std::find(exts.begin(), exts.end(), lowerExtension(path)) != exts.end();
}

std::uint64_t previewBytes(int width, int height) {
    return std::uint64_t(std::max(width, 0)) * std::uint64_t(std::max(height, 0)) *
           (3 * sizeof(float) + 3 * sizeof(std::uint8_t));
}

DisplayConfig resolveDisplayConfig() {
    DisplayConfig result;
    result.configPath = configSource();
    OCIO::ConstConfigRcPtr config = loadConfig(result.configPath);
    result.display = config->getDefaultDisplay();
    if (result.display.empty()) {
        throw Error(ErrorKind::Other, "OCIO config '" + result.configPath + "' has no display");
    }
    result.view = config->getDefaultView(result.display.c_str());
    if (result.view.empty()) {
        throw Error(ErrorKind::Other, "OCIO config '" + result.configPath + "' display '" +
                                          result.display + "' has no view");
    }
    return result;
}

void writePreview(const std::string& path, const Image& image, const DisplayConfig& dc,
                  const std::string& shownPathArg) {
    const std::string& shownPath = shownPathArg.empty() ? path : shownPathArg;
    const auto clean = [&](const std::string& m) { return oneLine(replaced(m, path, shownPath)); };
    OCIO::ConstConfigRcPtr config = loadConfig(dc.configPath);
    const std::size_t pixels = static_cast<std::size_t>(image.width) * image.height;
    if (image.width <= 0 || image.height <= 0 || image.rgba.size() != pixels * 4) {
        throw Error(ErrorKind::Other, "cannot write '" + shownPath + "': malformed image");
    }

    std::vector<float> rgb(pixels * 3);
    for (std::size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = image.rgba[i * 4 + c];
    }
    try {
        OCIO::DisplayViewTransformRcPtr transform = OCIO::DisplayViewTransform::Create();
        transform->setSrc(OCIO::ROLE_SCENE_LINEAR);
        transform->setDisplay(dc.display.c_str());
        transform->setView(dc.view.c_str());
        OCIO::ConstCPUProcessorRcPtr cpu = config->getProcessor(transform)->getDefaultCPUProcessor();
        OCIO::PackedImageDesc desc(rgb.data(), image.width, image.height, 3);
        cpu->apply(desc);
    } catch (const OCIO::Exception& e) {
        throw Error(ErrorKind::Other, "OCIO display '" + dc.display + "' view '" + dc.view +
                                          "' in '" + dc.configPath + "': " + oneLine(e.what()));
    }

    std::vector<std::uint8_t> bytes(rgb.size());
    for (std::size_t i = 0; i < rgb.size(); ++i) bytes[i] = quantise(rgb[i]);

    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
    if (!out) throw outputError("cannot write '" + shownPath + "': " + clean(OIIO::geterror()));
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("Software", "vdbmarch " VDBMARCH_VERSION);
    if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, bytes.data())) {
        const std::string message = clean(out->geterror());
        out->close();
        throw outputError("cannot write '" + shownPath + "': " + message);
    }
    if (!out->close()) throw outputError("cannot write '" + shownPath + "': " + clean(out->geterror()));
}

std::string describeDisplayConfig() {
    const std::string prefix = std::string("OCIO ") + OCIO::GetVersion() + " config ";
    try {
        const DisplayConfig dc = resolveDisplayConfig();
        return prefix + dc.configPath + " display '" + dc.display + "' view '" + dc.view + "'";
    } catch (const std::exception& e) {
        return prefix + configSource() + " unusable: " + e.what();
    }
}

}  // namespace vdbmarch
