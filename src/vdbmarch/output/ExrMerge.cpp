#include "vdbmarch/output/ExrMerge.h"

#include <OpenImageIO/imageio.h>
#include <fmt/format.h>

#include <cstdint>
#include <memory>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/output/ExrWriter.h"
#include "vdbmarch/output/PendingFile.h"
#include "vdbmarch/scene/Scene.h"

namespace vdbmarch {
namespace {

struct Tile {
    std::string path;
    OIIO::ImageSpec spec;
    std::string scene;
};

std::string windowText(const OIIO::ImageSpec& s) {
    return fmt::format("[{},{})x[{},{})", s.x, s.x + s.width, s.y, s.y + s.height);
}

Tile openTile(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw inputError(fmt::format("merge: cannot read tile '{}': {}", path, singleLine(OIIO::geterror())));
    Tile t{path, in->spec(), in->spec().get_string_attribute("vdbmarch:scene")};
    if (std::string(in->format_name()) != "openexr")
        throw inputError(fmt::format("merge: tile '{}' is not an OpenEXR file", path));
    if (t.scene.empty()) throw inputError(fmt::format("merge: tile '{}' has no vdbmarch:scene header", path));
    if (t.spec.depth != 1 || t.spec.width <= 0 || t.spec.height <= 0)
        throw inputError(fmt::format("merge: tile '{}' is not a 2D image", path));
    return t;
}

/// Same frame: scene, display window, channels and pixel type.
void checkSameFrame(const Tile& first, const Tile& t) {
    const auto& a = first.spec;
    const auto& b = t.spec;
    const auto differ = [&](const std::string& what) {
        return inputError(fmt::format("merge: tile '{}' is not of the same frame as '{}': its {} differs", t.path,
                                      first.path, what));
    };
    if (t.scene != first.scene) throw differ("scene (vdbmarch:scene)");
    if (a.full_x != b.full_x || a.full_y != b.full_y || a.full_width != b.full_width || a.full_height != b.full_height)
        throw differ("display window");
    if (a.nchannels != b.nchannels || a.channelnames != b.channelnames) throw differ("channel list");
    if (a.format != b.format || !a.channelformats.empty() || !b.channelformats.empty()) throw differ("pixel type");
}

bool overlap(const OIIO::ImageSpec& a, const OIIO::ImageSpec& b) {
    return a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;
}

/// Inside the display window, no two overlapping, and areas summing to it: then they cover
/// it exactly once.
void checkCover(const std::vector<Tile>& tiles) {
    const auto& full = tiles.front().spec;
    std::uint64_t area = 0;
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        const auto& s = tiles[i].spec;
        if (s.x < full.full_x || s.y < full.full_y || s.x + s.width > full.full_x + full.full_width ||
            s.y + s.height > full.full_y + full.full_height)
            throw inputError(fmt::format("merge: tile '{}' ({}) reaches outside the {}x{} frame", tiles[i].path,
                                         windowText(s), full.full_width, full.full_height));
        for (std::size_t j = 0; j < i; ++j)
            if (overlap(s, tiles[j].spec))
                throw inputError(fmt::format("merge: tiles '{}' ({}) and '{}' ({}) overlap", tiles[j].path,
                                             windowText(tiles[j].spec), tiles[i].path, windowText(s)));
        area += std::uint64_t(s.width) * std::uint64_t(s.height);
    }
    const std::uint64_t frame = std::uint64_t(full.full_width) * std::uint64_t(full.full_height);
    if (area != frame)
        throw inputError(fmt::format("merge: the {} tiles cover {} of the frame's {} pixels; a tile is missing",
                                     tiles.size(), area, frame));
}

}  // namespace

void mergeTiles(const std::vector<std::string>& paths, const std::string& output) {
    if (paths.empty()) throw usageError("merge: no tiles given");
    if (!hasExrExtension(output)) throw usageError(fmt::format("merge -o {}: the output must end in .exr", output));
    std::vector<Tile> tiles;
    for (const auto& p : paths) {
        tiles.push_back(openTile(p));
        checkSameFrame(tiles.front(), tiles.back());
    }
    checkCover(tiles);
    const auto& full = tiles.front().spec;
    if (full.full_width > kMaxResolution || full.full_height > kMaxResolution)
        throw inputError(fmt::format("merge: tile '{}' claims a {}x{} frame, over the limit of {} pixels a side",
                                     tiles.front().path, full.full_width, full.full_height, kMaxResolution));
    const std::uint64_t frameBytes = std::uint64_t(full.pixel_bytes()) * std::uint64_t(full.full_width) *
                                     std::uint64_t(full.full_height);
    if (!fitsMemoryBudget(frameBytes))
        throw usageError(overBudgetMessage(fmt::format("merge: the {}x{} frame", full.full_width, full.full_height),
                                           frameBytes));

    OIIO::ImageSpec spec = tiles.front().spec;
    spec.x = spec.full_x;
    spec.y = spec.full_y;
    spec.width = spec.full_width;
    spec.height = spec.full_height;
    spec.tile_width = spec.tile_height = spec.tile_depth = 0;  // written as scanlines, like a render
    float seconds = 0;
    for (const Tile& t : tiles) seconds += t.spec.get_float_attribute("vdbmarch:renderSeconds", 0.0f);
    spec.attribute("vdbmarch:renderSeconds", seconds);

    const std::size_t pixelBytes = spec.pixel_bytes();
    const std::size_t rowBytes = pixelBytes * std::size_t(spec.width);
    std::vector<unsigned char> pixels(rowBytes * std::size_t(spec.height));
    for (const Tile& t : tiles) {
        auto in = OIIO::ImageInput::open(t.path);
        unsigned char* at = pixels.data() + std::size_t(t.spec.y - spec.y) * rowBytes +
                            std::size_t(t.spec.x - spec.x) * pixelBytes;
        // In the file's own type: the pixels are copied, never converted.
        if (!in || !in->read_image(0, 0, 0, spec.nchannels, spec.format, at, OIIO::stride_t(pixelBytes),
                                   OIIO::stride_t(rowBytes)))
            throw inputError(fmt::format("merge: cannot read the pixels of '{}': {}", t.path,
                                         singleLine(in ? in->geterror() : OIIO::geterror())));
    }

    checkWritableDirectory(output);
    PendingFile file(output);
    auto out = OIIO::ImageOutput::create(file.tempPath());
    if (!out || !out->open(file.tempPath(), spec) || !out->write_image(spec.format, pixels.data()) || !out->close())
        throw outputError(fmt::format("merge: cannot write '{}': {}", output,
                                      singleLine(out ? out->geterror() : OIIO::geterror())));
    commitTogether({&file});
}

}  // namespace vdbmarch
