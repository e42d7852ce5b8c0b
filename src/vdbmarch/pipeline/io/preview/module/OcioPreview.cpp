/// @file OcioPreview.cpp
/// The preview module: OCIO's display/view transform and OIIO's writers, behind the
/// table of PreviewModuleApi.h.
#include "vdbmarch/pipeline/io/preview/module/PreviewModuleApi.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>
#include <memory>
#include <tuple>
#include <utility>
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

/// The config file to use and the kind of error its failure is: a bad --ocio is the
/// user's flag or $OCIO (usage); the bundled config is the install's (other).
std::pair<std::string, ErrorKind> configSource(const DisplayChoice& choice, const std::string& bundled) {
    if (!choice.config.empty()) return {choice.config, ErrorKind::Usage};
    const char* env = std::getenv("OCIO");
    if (env && *env) return {env, ErrorKind::Usage};  // the user's setting, like --ocio
    if (bundled.empty())
        throw Error(ErrorKind::Other, std::string("vdbmarch's OCIO config is not beside the executable (") +
                                          kBundledConfig + " next to or above its folder); set $OCIO or --ocio");
    return {bundled, ErrorKind::Other};
}

OCIO::ConstConfigRcPtr loadConfig(const std::string& path, ErrorKind kind = ErrorKind::Other) {
    silenceOcio();
    try {
        return OCIO::Config::CreateFromFile(path.c_str());
    } catch (const OCIO::Exception& e) {
        throw Error(kind, "cannot load OCIO config '" + path + "': " + oneLine(e.what()));
    }
}

std::string joined(const std::vector<std::string>& names) {
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "'" : ", '") + n + "'";
    return out;
}

std::vector<std::string> displaysOf(const OCIO::ConstConfigRcPtr& config) {
    std::vector<std::string> out;
    for (int i = 0; i < config->getNumDisplays(); ++i) out.emplace_back(config->getDisplay(i));
    return out;
}

std::vector<std::string> viewsOf(const OCIO::ConstConfigRcPtr& config, const std::string& display) {
    std::vector<std::string> out;
    for (int i = 0; i < config->getNumViews(display.c_str()); ++i) out.emplace_back(config->getView(display.c_str(), i));
    return out;
}

bool has(const std::vector<std::string>& names, const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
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

std::vector<std::string> supportedExtensions() {
    std::vector<std::string> out;
    for (const char* ext : {".png", ".jpg", ".jpeg", ".tif", ".tiff"})
        if (OIIO::ImageOutput::create(std::string("preview") + ext)) out.push_back(ext);
    OIIO::geterror();  // clear what a missing plugin left
    return out;
}

/// The sources of every FileTransform inside `t` (groups opened), resolved as OCIO will.
void collectFiles(const OCIO::ConstTransformRcPtr& t, const OCIO::ConstContextRcPtr& context,
                  std::set<std::string>& out) {
    if (!t) return;
    if (const auto f = OCIO::DynamicPtrCast<const OCIO::FileTransform>(t)) {
        try {
            if (const char* path = context->resolveFileLocation(f->getSrc())) out.insert(path);
        } catch (const OCIO::Exception&) {
            // Not found: building the processor names it, if the view needs it.
        }
    } else if (const auto g = OCIO::DynamicPtrCast<const OCIO::GroupTransform>(t)) {
        for (int i = 0; i < g->getNumTransforms(); ++i) collectFiles(g->getTransform(i), context, out);
    }
}

/// Every file any colour space, look, view transform or named transform of the config
/// names: more than one view reads, so that nothing it reads escapes the guard.
std::vector<std::string> referencedFiles(const DisplayChoice& choice, const std::string& bundled) {
    const auto [path, kind] = configSource(choice, bundled);
    const OCIO::ConstConfigRcPtr config = loadConfig(path, kind);
    const OCIO::ConstContextRcPtr context = config->getCurrentContext();
    std::set<std::string> files;
    const int spaces = config->getNumColorSpaces(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL);
    for (int i = 0; i < spaces; ++i) {
        const char* name = config->getColorSpaceNameByIndex(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL, i);
        if (const auto cs = config->getColorSpace(name))
            for (const auto dir : {OCIO::COLORSPACE_DIR_TO_REFERENCE, OCIO::COLORSPACE_DIR_FROM_REFERENCE})
                collectFiles(cs->getTransform(dir), context, files);
    }
    for (int i = 0; i < config->getNumLooks(); ++i)
        if (const auto look = config->getLook(config->getLookNameByIndex(i))) {
            collectFiles(look->getTransform(), context, files);
            collectFiles(look->getInverseTransform(), context, files);
        }
    for (int i = 0; i < config->getNumViewTransforms(); ++i)
        if (const auto vt = config->getViewTransform(config->getViewTransformNameByIndex(i)))
            for (const auto dir : {OCIO::VIEWTRANSFORM_DIR_TO_REFERENCE, OCIO::VIEWTRANSFORM_DIR_FROM_REFERENCE})
                collectFiles(vt->getTransform(dir), context, files);
    for (int i = 0; i < config->getNumNamedTransforms(OCIO::NAMEDTRANSFORM_ALL); ++i)
        if (const auto nt = config->getNamedTransform(config->getNamedTransformNameByIndex(OCIO::NAMEDTRANSFORM_ALL, i)))
            for (const auto dir : {OCIO::TRANSFORM_DIR_FORWARD, OCIO::TRANSFORM_DIR_INVERSE})
                collectFiles(nt->getTransform(dir), context, files);
    return {files.begin(), files.end()};
}

/// The scene-linear → display/view processor of `dc`, built once per process and kept:
/// resolve() builds it before the volume is read, so a missing or broken LUT fails then.
OCIO::ConstCPUProcessorRcPtr displayProcessor(const DisplayConfig& dc, ErrorKind kind, const std::string& origin = "") {
    static std::mutex mutex;
    static std::map<std::tuple<std::string, std::string, std::string>, OCIO::ConstCPUProcessorRcPtr> built;
    const std::lock_guard<std::mutex> lock(mutex);
    const auto key = std::make_tuple(dc.configPath, dc.display, dc.view);
    if (const auto it = built.find(key); it != built.end()) return it->second;
    const OCIO::ConstConfigRcPtr config = loadConfig(dc.configPath, kind);
    try {
        OCIO::DisplayViewTransformRcPtr transform = OCIO::DisplayViewTransform::Create();
        transform->setSrc(OCIO::ROLE_SCENE_LINEAR);
        transform->setDisplay(dc.display.c_str());
        transform->setView(dc.view.c_str());
        OCIO::ConstCPUProcessorRcPtr cpu = config->getProcessor(transform)->getDefaultCPUProcessor();
        built.emplace(key, cpu);
        return cpu;
    } catch (const OCIO::Exception& e) {
        throw Error(kind, origin + "OCIO config '" + dc.configPath + "' display '" + dc.display + "' view '" + dc.view +
                              "' cannot be built: " + oneLine(e.what()));
    }
}

DisplayConfig resolve(const DisplayChoice& choice, const std::string& bundled) {
    DisplayConfig result;
    ErrorKind kind;
    std::tie(result.configPath, kind) = configSource(choice, bundled);
    OCIO::ConstConfigRcPtr config = loadConfig(result.configPath, kind);
    const std::vector<std::string> displays = displaysOf(config);
    if (!choice.display.empty() && !has(displays, choice.display))
        throw usageError("--display '" + choice.display + "': OCIO config '" + result.configPath +
                         "' has no such display; it has " + joined(displays));
    result.display = choice.display.empty() ? config->getDefaultDisplay() : choice.display;
    if (result.display.empty()) {
        throw Error(kind, "OCIO config '" + result.configPath + "' has no display");
    }
    const std::vector<std::string> views = viewsOf(config, result.display);
    if (!choice.view.empty() && !has(views, choice.view))
        throw usageError("--view '" + choice.view + "': display '" + result.display + "' of OCIO config '" +
                         result.configPath + "' has no such view; it has " + joined(views));
    result.view = choice.view.empty() ? config->getDefaultView(result.display.c_str()) : choice.view;
    if (result.view.empty()) {
        throw Error(kind, "OCIO config '" + result.configPath + "' display '" + result.display + "' has no view");
    }
    // Named as the setting it came from, like the file guard's refusals (Preview.cpp).
    const std::string origin = !choice.config.empty() ? "--ocio: " : kind == ErrorKind::Usage ? "$OCIO: " : "";
    displayProcessor(result, kind, origin);
    return result;
}

std::string displayList(const DisplayChoice& choice, const std::string& bundled) {
    const auto [path, kind] = configSource(choice, bundled);
    OCIO::ConstConfigRcPtr config = loadConfig(path, kind);
    std::string out = "OCIO config " + path + "\n";
    const std::string defaultDisplay = config->getDefaultDisplay();
    for (const std::string& d : displaysOf(config)) {
        out += "display '" + d + "'" + (d == defaultDisplay ? " (default)" : "") + "\n";
        const std::string defaultView = config->getDefaultView(d.c_str());
        for (const std::string& v : viewsOf(config, d))
            out += "  view '" + v + "'" + (v == defaultView ? " (default)" : "") + "\n";
    }
    return out;
}


/// `bytes` into a new `path`, every write and the close checked (EFBIG under a file-size
/// limit, ENOSPC): an outputError naming `shownPath` and the cause otherwise.
void writeFully(const std::string& path, const std::vector<unsigned char>& bytes, const std::string& shownPath) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0) throw outputError("cannot write '" + shownPath + "': " + std::strerror(errno));
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            const std::string why = n < 0 ? std::strerror(errno) : "nothing written";
            ::close(fd);
            throw outputError("cannot write '" + shownPath + "': " + why);
        }
        done += std::size_t(n);
    }
    if (::close(fd) != 0) throw outputError("cannot write '" + shownPath + "': " + std::strerror(errno));
}

void write(const std::string& path, const Image& image, const DisplayConfig& dc, const std::string& shownPathArg) {
    const std::string& shownPath = shownPathArg.empty() ? path : shownPathArg;
    const auto clean = [&](const std::string& m) { return oneLine(replaced(m, path, shownPath)); };
    const std::size_t pixels = static_cast<std::size_t>(image.width) * image.height;
    const int channel[3] = {image.channelIndex("R"), image.channelIndex("G"), image.channelIndex("B")};
    if (!image.wellFormed() || channel[0] < 0 || channel[1] < 0 || channel[2] < 0) {
        throw Error(ErrorKind::Other, "cannot write '" + shownPath + "': malformed image");
    }

    // The beauty's R, G, B wherever the film keeps them; the display transform sees no alpha.
    std::vector<float> rgb(pixels * 3);
    const std::size_t stride = image.channels.size();
    // --exposure scales the scene-linear values the view sees (a power of two: exact).
    const float gain = dc.exposure == 0 ? 1.0f : float(std::exp2(dc.exposure));
    for (std::size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = gain * image.values[i * stride + std::size_t(channel[c])];
    }
    const OCIO::ConstCPUProcessorRcPtr cpu = displayProcessor(dc, ErrorKind::Other);
    try {
        OCIO::PackedImageDesc desc(rgb.data(), image.width, image.height, 3);
        cpu->apply(desc);
    } catch (const OCIO::Exception& e) {
        throw Error(ErrorKind::Other, "OCIO display '" + dc.display + "' view '" + dc.view +
                                          "' in '" + dc.configPath + "': " + oneLine(e.what()));
    }

    std::vector<std::uint8_t> bytes(rgb.size());
    for (std::size_t i = 0; i < rgb.size(); ++i) bytes[i] = quantise(rgb[i]);
    std::vector<float>().swap(rgb);  // the encoded file takes its place in previewBytes()

    // Encoded in memory, written by writeFully(): OIIO's PNG and TIFF writers report
    // success when the file could not be written (a full disk, a file-size limit).
    std::vector<unsigned char> encoded;
    {
        OIIO::Filesystem::IOVecOutput memory(encoded);
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
        if (!out) throw outputError("cannot write '" + shownPath + "': " + clean(OIIO::geterror()));
        if (!out->supports("ioproxy")) throw outputError("cannot write '" + shownPath + "': its format writes only to files");
        out->set_ioproxy(&memory);
        OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
        spec.attribute("Software", "vdbmarch " VDBMARCH_VERSION);
        if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, bytes.data())) {
            const std::string message = clean(out->geterror());
            out->close();
            throw outputError("cannot write '" + shownPath + "': " + message);
        }
        if (!out->close()) throw outputError("cannot write '" + shownPath + "': " + clean(out->geterror()));
    }
    writeFully(path, encoded, shownPath);
}

std::string describe(const std::string& bundled) {
    const std::string prefix = std::string("OCIO ") + OCIO::GetVersion() + " config ";
    try {
        const DisplayConfig dc = resolve({}, bundled);
        return prefix + dc.configPath + " display '" + dc.display + "' view '" + dc.view + "'";
    } catch (const std::exception& e) {
        return prefix + "unusable: " + e.what();
    }
}

/// Runs `f`, turning what it throws into `status`: nothing may unwind into the loader.
template <typename F>
void guarded(PreviewStatus& status, F&& f) {
    try {
        f();
        status = {};
    } catch (const Error& e) {
        status = {false, e.kind(), e.what()};
    } catch (const std::exception& e) {
        status = {false, ErrorKind::Other, oneLine(e.what())};
    } catch (...) {
        status = {false, ErrorKind::Other, "unknown error in the preview module"};
    }
}

const PreviewModuleApi kApi = {
    kPreviewModuleAbi,
    [](const DisplayChoice& c, const std::string& bundled, std::vector<std::string>& out, PreviewStatus& st) {
        guarded(st, [&] { out = referencedFiles(c, bundled); });
    },
    [](const DisplayChoice& c, const std::string& bundled, DisplayConfig& out, PreviewStatus& st) {
        guarded(st, [&] { out = resolve(c, bundled); });
    },
    [](const DisplayChoice& c, const std::string& bundled, std::string& out, PreviewStatus& st) {
        guarded(st, [&] { out = displayList(c, bundled); });
    },
    [](std::vector<std::string>& out) {
        try {
            out = supportedExtensions();
        } catch (...) {
            out.clear();
        }
    },
    [](const std::string& path, const Image& image, const DisplayConfig& dc, const std::string& shown,
       PreviewStatus& st) { guarded(st, [&] { write(path, image, dc, shown); }); },
    [](const std::string& bundled, std::string& out) {
        try {
            out = describe(bundled);
        } catch (...) {
            out = "OCIO unusable";
        }
    },
};

}  // namespace
}  // namespace vdbmarch

extern "C" __attribute__((visibility("default"))) const vdbmarch::PreviewModuleApi* vdbmarch_preview_module() {
    return &vdbmarch::kApi;
}
