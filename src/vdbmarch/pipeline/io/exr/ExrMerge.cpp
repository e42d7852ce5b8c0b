#include "vdbmarch/pipeline/io/exr/ExrMerge.h"

#include <ImfChannelList.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfMatrixAttribute.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfTestFile.h>
#include <fmt/format.h>

#include <Imath/half.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/MemoryBudget.h"
#include "vdbmarch/pipeline/io/exr/ExrInputStream.h"
#include "vdbmarch/pipeline/io/exr/ExrLibrary.h"
#include "vdbmarch/pipeline/io/exr/ExrWriter.h"
#include "vdbmarch/pipeline/io/DistinctFiles.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/scene/Scene.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch {
namespace {

/// An axis-aligned pixel box [x0, x1) × [y0, y1), 64-bit so that no claimed window wraps.
struct Window {
    std::int64_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    std::int64_t width() const { return x1 - x0; }
    std::int64_t height() const { return y1 - y0; }
};

Window windowOf(const Imath::Box2i& b) {
    return {b.min.x, b.min.y, std::int64_t(b.max.x) + 1, std::int64_t(b.max.y) + 1};
}

struct Tile {
    std::string path;
    std::string name;  ///< path as error lines show it
    Imf::Header header;
    Window data, display;
    std::string scene;
};

std::string windowText(const Window& w) { return fmt::format("[{},{})x[{},{})", w.x0, w.x1, w.y0, w.y1); }

Tile openTile(const std::string& pathArg) {
    const std::string path = shownPath(pathArg);
    GuardedInput file(pathArg);
    if (!file.ok()) throw inputError("merge: " + guardMessage("tile", pathArg, file.problem()));
    ExrInputStream stream(file, pathArg);
    bool tiled = false, deep = false, multiPart = false;
    if (!Imf::isOpenExrFile(stream, tiled, deep, multiPart))
        throw inputError(fmt::format("merge: tile '{}' is not an OpenEXR file", path));
    if (deep) throw inputError(fmt::format("merge: tile '{}' is a deep image, not a 2D image", path));
    stream.seekg(0);
    try {
        Imf::InputFile in(stream);
        const auto* scene = in.header().findTypedAttribute<Imf::StringAttribute>("vdbmarch:scene");
        Tile t{pathArg, path, in.header(), windowOf(in.header().dataWindow()), windowOf(in.header().displayWindow()),
               scene ? scene->value() : ""};
        if (t.scene.empty()) throw inputError(fmt::format("merge: tile '{}' has no vdbmarch:scene header", path));
        if (t.data.width() <= 0 || t.data.height() <= 0 || t.header.channels().begin() == t.header.channels().end())
            throw inputError(fmt::format("merge: tile '{}' is not a 2D image", path));
        return t;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw inputError(fmt::format("merge: cannot read tile '{}': {}", path, exrMessage(e.what(), "", "")));
    }
}

bool sameType(const Imf::ChannelList& a, const Imf::ChannelList& b) {
    auto i = a.begin(), j = b.begin();
    for (; i != a.end() && j != b.end(); ++i, ++j)
        if (i.channel().type != j.channel().type) return false;
    return true;
}

std::vector<std::string> namesOf(const Imf::ChannelList& channels) {
    std::vector<std::string> out;
    for (auto c = channels.begin(); c != channels.end(); ++c) out.emplace_back(c.name());
    return out;
}

/// Same frame: scene, display window, channels and their pixel types (with layers, Z is
/// float beside half channels: model.md §9).
void checkSameFrame(const Tile& first, const Tile& t) {
    const auto differ = [&](const std::string& what) {
        return inputError(fmt::format("merge: tile '{}' is not of the same frame as '{}': its {} differs", t.name,
                                      first.name, what));
    };
    if (t.scene != first.scene) throw differ("scene (vdbmarch:scene)");
    const Window &a = first.display, &b = t.display;
    if (a.x0 != b.x0 || a.y0 != b.y0 || a.x1 != b.x1 || a.y1 != b.y1) throw differ("display window");
    const Imf::ChannelList &ca = first.header.channels(), &cb = t.header.channels();
    if (namesOf(ca) != namesOf(cb)) throw differ("channel list");
    if (!sameType(ca, cb)) throw differ("pixel type");
}

bool overlap(const Window& a, const Window& b) { return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1; }

/// Inside the display window, no two overlapping, and areas summing to it: then they cover
/// it exactly once.
void checkCover(const std::vector<Tile>& tiles) {
    const Window& full = tiles.front().display;
    std::uint64_t area = 0;
    for (std::size_t i = 0; i < tiles.size(); ++i) {
        const Window& s = tiles[i].data;
        if (s.x0 < full.x0 || s.y0 < full.y0 || s.x1 > full.x1 || s.y1 > full.y1)
            throw inputError(fmt::format("merge: tile '{}' ({}) reaches outside the {}x{} frame", tiles[i].name,
                                         windowText(s), full.width(), full.height()));
        for (std::size_t j = 0; j < i; ++j)
            if (overlap(s, tiles[j].data))
                throw inputError(fmt::format("merge: tiles '{}' ({}) and '{}' ({}) overlap", tiles[j].name,
                                             windowText(tiles[j].data), tiles[i].name, windowText(s)));
        area += std::uint64_t(s.width()) * std::uint64_t(s.height());
    }
    const std::uint64_t frame = std::uint64_t(full.width()) * std::uint64_t(full.height());
    if (area != frame)
        throw inputError(fmt::format("merge: the {} tiles cover {} of the frame's {} pixels; a tile is missing",
                                     tiles.size(), area, frame));
}

std::size_t bytesOf(Imf::PixelType t) { return t == Imf::HALF ? 2 : 4; }

/// Every channel of the frame, interleaved in the file's own type, as slices addressed by
/// absolute pixel: each tile's data window lands at its place, never converted.
Imf::FrameBuffer frameSlices(const Imf::ChannelList& channels, const Window& full, unsigned char* pixels,
                             std::size_t pixelBytes) {
    const std::size_t rowBytes = pixelBytes * std::size_t(full.width());
    Imf::FrameBuffer fb;
    std::size_t offset = 0;
    for (auto c = channels.begin(); c != channels.end(); ++c) {
        char* base = reinterpret_cast<char*>(pixels) + offset - std::ptrdiff_t(full.y0) * std::ptrdiff_t(rowBytes) -
                     std::ptrdiff_t(full.x0) * std::ptrdiff_t(pixelBytes);
        fb.insert(c.name(), Imf::Slice(c.channel().type, base, pixelBytes, rowBytes));
        offset += bytesOf(c.channel().type);
    }
    return fb;
}

/// A tile's pixels as read into the frame: every value finite and not negative, as every
/// channel vdbmarch writes is (radiance, alpha, transmittance, depth). A damaged or
/// tampered tile is refused by tile, pixel and channel rather than merged.
void checkTilePixels(const Tile& t, const Imf::ChannelList& channels, const Window& full,
                     const unsigned char* pixels, std::size_t pixelBytes) {
    const std::size_t rowBytes = pixelBytes * std::size_t(full.width());
    for (std::int64_t y = t.data.y0; y < t.data.y1; ++y)
        for (std::int64_t x = t.data.x0; x < t.data.x1; ++x) {
            const unsigned char* p = pixels + std::size_t(y - full.y0) * rowBytes + std::size_t(x - full.x0) * pixelBytes;
            for (auto c = channels.begin(); c != channels.end(); ++c) {
                float v = 0;
                if (c.channel().type == Imf::HALF) {
                    Imath::half h;
                    std::memcpy(&h, p, sizeof h);
                    v = float(h);
                } else if (c.channel().type == Imf::FLOAT) {
                    std::memcpy(&v, p, sizeof v);
                }
                p += bytesOf(c.channel().type);
                if (std::isfinite(v) && !(v < 0)) continue;
                throw inputError(fmt::format("merge: tile '{}' pixel ({}, {}) channel {} is {}: a damaged tile (vdbmarch "
                                             "writes only finite values of at least 0)",
                                             t.name, x, y, c.name(), std::isfinite(v) ? fmt::format("{:g}", v)
                                                                                       : std::isnan(v) ? "NaN" : "Inf"));
            }
        }
}

/// What merge copies from a tile's header into the output: finite, and a scene that reads.
void checkTileHeader(const Tile& t) {
    const auto* seconds = t.header.findTypedAttribute<Imf::FloatAttribute>("vdbmarch:renderSeconds");
    if (seconds && !(std::isfinite(seconds->value()) && seconds->value() >= 0))
        throw inputError(fmt::format("merge: tile '{}' has vdbmarch:renderSeconds = {:g}, not a time", t.name,
                                     seconds->value()));
    for (const char* name : {"worldToCamera", "worldToNDC"})
        if (const auto* m = t.header.findTypedAttribute<Imf::M44fAttribute>(name))
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j)
                    if (!std::isfinite(m->value()[i][j]))
                        throw inputError(fmt::format("merge: tile '{}' has a non-finite {} matrix", t.name, name));
    try {
        sceneFromJson(t.scene, "", "");
    } catch (const Error& e) {
        throw inputError(fmt::format("merge: tile '{}' has a vdbmarch:scene that is not a valid scene: {}", t.name,
                                     e.what()));
    }
    for (auto c = t.header.channels().begin(); c != t.header.channels().end(); ++c)
        if (c.channel().type == Imf::UINT || c.channel().xSampling != 1 || c.channel().ySampling != 1)
            throw inputError(fmt::format("merge: tile '{}' channel {} is not a float or half channel of every pixel "
                                         "(vdbmarch writes no other)", t.name, c.name()));
}

}  // namespace

void mergeTiles(const std::vector<std::string>& paths, const std::string& output) {
    if (paths.empty()) throw usageError("merge: no tiles given");
    if (!hasExrExtension(output)) throw usageError(fmt::format("merge -o {}: the output must end in .exr", output));
    {
        std::vector<NamedFile> inputs;
        for (const std::string& p : paths) inputs.push_back({"tile", p});
        requireDistinctFiles({{"merge -o", output}}, inputs);  // the output must not replace a tile
    }
    useExrThreads();
    std::vector<Tile> tiles;
    for (const auto& p : paths) {
        tiles.push_back(openTile(p));
        checkTileHeader(tiles.back());
        checkSameFrame(tiles.front(), tiles.back());
    }
    checkCover(tiles);
    const Window full = tiles.front().display;
    if (full.width() > kMaxResolution || full.height() > kMaxResolution)
        throw inputError(fmt::format("merge: tile '{}' claims a {}x{} frame, over the limit of {} pixels a side",
                                     tiles.front().name, full.width(), full.height(), kMaxResolution));
    const Imf::ChannelList& channels = tiles.front().header.channels();
    std::size_t pixelBytes = 0;
    for (auto c = channels.begin(); c != channels.end(); ++c) pixelBytes += bytesOf(c.channel().type);
    const std::uint64_t frameBytes = std::uint64_t(pixelBytes) * std::uint64_t(full.width()) *
                                     std::uint64_t(full.height());
    if (!fitsMemoryBudget(frameBytes))
        throw usageError(overBudgetMessage(fmt::format("merge: the {}x{} frame", full.width(), full.height()),
                                           frameBytes));

    std::vector<unsigned char> pixels(frameBytes);
    const Imf::FrameBuffer fb = frameSlices(channels, full, pixels.data(), pixelBytes);
    float seconds = 0;
    for (const Tile& t : tiles) {
        const auto* s = t.header.findTypedAttribute<Imf::FloatAttribute>("vdbmarch:renderSeconds");
        seconds += s ? s->value() : 0.0f;
        try {
            GuardedInput file(t.path);
            if (!file.ok()) throw std::runtime_error(file.problem());
            ExrInputStream stream(file, t.path);
            Imf::InputFile in(stream);
            in.setFrameBuffer(fb);
            in.readPixels(in.header().dataWindow().min.y, in.header().dataWindow().max.y);
        } catch (const std::exception& e) {
            throw inputError(fmt::format("merge: cannot read the pixels of '{}': {}", t.name,
                                         exrMessage(e.what(), "", "")));
        }
        checkTilePixels(t, channels, full, pixels.data(), pixelBytes);
    }

    // The first tile's header, written as scanlines over the whole frame like a render.
    Imf::Header header = tiles.front().header;
    header.dataWindow() = header.displayWindow();
    for (const char* name : {"tiles", "type", "chunkCount", "name", "version"}) header.erase(name);
    header.insert("vdbmarch:renderSeconds", Imf::FloatAttribute(seconds));

    checkWritableDirectory(output);
    PendingFile file(output);
    try {
        Imf::OutputFile out(file.tempPath().c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(int(full.height()));
    } catch (const std::exception& e) {
        throw outputError(fmt::format("merge: cannot write '{}': {}", shownPath(output),
                                      exrMessage(e.what(), file.tempPath(), output)));
    }
    commitTogether({&file});
}

}  // namespace vdbmarch
