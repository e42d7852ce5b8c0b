#include "vdbmarch/pipeline/io/exr/ExrCheck.h"

#include "vdbmarch/pipeline/io/exr/ExrInputStream.h"
#include "vdbmarch/pipeline/io/exr/ExrLibrary.h"

#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineInputFile.h>
#include <ImfFrameBuffer.h>
#include <ImfFloatAttribute.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStringAttribute.h>
#include <ImfTestFile.h>

#include <algorithm>
#include <optional>
#include <vector>

namespace vdbmarch {

bool isCompleteExr(const std::string& path, const ExrWindows& w) {
    try {
        GuardedInput file(path);
        if (!file.ok()) return false;
        ExrInputStream stream(file, path);
        bool tiled = false, deep = false, multiPart = false;
        if (!Imf::isOpenExrFile(stream, tiled, deep, multiPart) || deep || multiPart) return false;
        stream.seekg(0);
        useExrThreads();
        Imf::InputFile in(stream);
        const Imath::Box2i data = in.header().dataWindow(), display = in.header().displayWindow();
        const int width = data.max.x - data.min.x + 1, height = data.max.y - data.min.y + 1;
        if (width <= 0 || height <= 0 || data.min.x != w.x || data.min.y != w.y || width != w.width ||
            height != w.height || display.min.x != 0 || display.min.y != 0 ||
            display.max.x + 1 != w.fullWidth || display.max.y + 1 != w.fullHeight)
            return false;
        const Imf::ChannelList& channels = in.header().channels();
        if (!w.channels.empty()) {
            std::vector<std::string> want = w.channels, have;
            for (auto c = channels.begin(); c != channels.end(); ++c) have.emplace_back(c.name());
            std::sort(want.begin(), want.end());
            std::sort(have.begin(), have.end());
            if (want != have) return false;
        }
        // A band of rows at a time, as float: a header may claim any size.
        constexpr int kRows = 64;
        const std::size_t plane = std::size_t(width) * kRows;
        std::size_t count = 0;
        for (auto c = channels.begin(); c != channels.end(); ++c) ++count;
        std::vector<float> band(plane * count);
        for (int y = data.min.y; y <= data.max.y; y += kRows) {
            const int end = std::min(y + kRows - 1, data.max.y);
            Imf::FrameBuffer fb;
            const std::ptrdiff_t origin = std::ptrdiff_t(y) * width + data.min.x;
            float* at = band.data();
            for (auto c = channels.begin(); c != channels.end(); ++c, at += plane)
                fb.insert(c.name(), Imf::Slice(Imf::FLOAT, (char*)(at - origin), sizeof(float),
                                               sizeof(float) * std::size_t(width)));
            in.setFrameBuffer(fb);
            in.readPixels(y, end);
        }
        return true;
    } catch (...) {
        return false;
    }
}

bool isCompleteDeepExr(const std::string& path, const ExrWindows& w, double deepOpacity) {
    try {
        GuardedInput file(path);
        if (!file.ok()) return false;
        ExrInputStream stream(file, path);
        bool tiled = false, deep = false, multiPart = false;
        if (!Imf::isOpenExrFile(stream, tiled, deep, multiPart) || !deep || tiled || multiPart) return false;
        stream.seekg(0);
        useExrThreads();
        Imf::DeepScanLineInputFile in(stream);
        const Imath::Box2i data = in.header().dataWindow(), display = in.header().displayWindow();
        const int width = data.max.x - data.min.x + 1, height = data.max.y - data.min.y + 1;
        if (width != w.width || height != w.height || data.min.x != w.x || data.min.y != w.y || display.min.x != 0 ||
            display.min.y != 0 || display.max.x + 1 != w.fullWidth || display.max.y + 1 != w.fullHeight)
            return false;
        if (deepOpacity > 0) {
            const auto* a = in.header().findTypedAttribute<Imf::FloatAttribute>("vdbmarch:deepOpacity");
            if (!a || a->value() != float(deepOpacity)) return false;
        }
        // A band of rows at a time: the counts are what a cut-short file lacks.
        constexpr int kRows = 64;
        std::vector<unsigned int> counts(std::size_t(width) * kRows);
        for (int y = data.min.y; y <= data.max.y; y += kRows) {
            Imf::DeepFrameBuffer fb;
            const std::ptrdiff_t origin = std::ptrdiff_t(y) * width + data.min.x;
            fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, (char*)(counts.data() - origin), sizeof(unsigned),
                                                 sizeof(unsigned) * std::size_t(width)));
            in.setFrameBuffer(fb);
            in.readPixelSampleCounts(y, std::min(y + kRows - 1, data.max.y));
        }
        return true;
    } catch (...) {
        return false;
    }
}

namespace {

/// The header of the EXR at `path`, read through the file guard; nullopt when it cannot be.
std::optional<Imf::Header> headerOf(const std::string& path) {
    try {
        GuardedInput file(path);
        if (!file.ok()) return std::nullopt;
        ExrInputStream stream(file, path);
        if (!Imf::isOpenExrFile(stream)) return std::nullopt;
        stream.seekg(0);
        Imf::InputFile in(stream);
        return in.header();
    } catch (...) {
        return std::nullopt;
    }
}

}  // namespace

std::string exrSceneJson(const std::string& path) {
    const std::optional<Imf::Header> header = headerOf(path);
    const auto* scene = header ? header->findTypedAttribute<Imf::StringAttribute>("vdbmarch:scene") : nullptr;
    return scene ? scene->value() : "";
}

bool exrMediumIsEmpty(const std::string& path) {
    const std::optional<Imf::Header> header = headerOf(path);
    const auto* medium = header ? header->findTypedAttribute<Imf::StringAttribute>("vdbmarch:medium") : nullptr;
    return medium && medium->value() == "empty";
}

}  // namespace vdbmarch
