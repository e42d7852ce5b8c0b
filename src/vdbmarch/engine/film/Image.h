#pragma once
/// @file Image.h
/// The film: linear float channels, named as they will be in the EXR, interleaved per
/// pixel, row 0 at the top. The frame's beauty is premultiplied "R", "G", "B", "A"
/// (model.md §5); output layers (model.md §9) add channels by name ("layer.R", "Z", …)
/// and every stage after the integrator (checks, EXR writer, merge, preview) goes by the
/// names. It may hold only a window of the frame (a crop or tile): its pixels are then
/// frame pixels [x, x + width) × [y, y + height) of a fullWidth × fullHeight frame.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace vdbmarch {

struct Image {
    int width = 0;
    int height = 0;
    int x = 0, y = 0;                 ///< where the window starts in the frame
    int fullWidth = 0, fullHeight = 0;  ///< the frame
    std::vector<std::string> channels;  ///< names, in storage order
    std::vector<float> values;  ///< width * height * channels.size(), row-major, top row first

    /// The beauty's channels, in this order.
    static const std::vector<std::string>& beauty() {
        static const std::vector<std::string> names = {"R", "G", "B", "A"};
        return names;
    }

    Image() = default;
    Image(int w, int h, const std::vector<std::string>& names = beauty())
        : width(w), height(h), fullWidth(w), fullHeight(h), channels(names),
          values(static_cast<std::size_t>(w) * h * names.size(), 0.0f) {}
    /// @brief The window [x0, x0 + w) × [y0, y0 + h) of a frameW × frameH frame.
    Image(int x0, int y0, int w, int h, int frameW, int frameH, const std::vector<std::string>& names = beauty())
        : Image(w, h, names) {
        x = x0;
        y = y0;
        fullWidth = frameW;
        fullHeight = frameH;
    }

    bool isWindow() const { return x != 0 || y != 0 || width != fullWidth || height != fullHeight; }
    int channelCount() const { return static_cast<int>(channels.size()); }
    /// @brief The index of channel `name`, −1 if there is none.
    int channelIndex(const std::string& name) const {
        for (std::size_t c = 0; c < channels.size(); ++c)
            if (channels[c] == name) return static_cast<int>(c);
        return -1;
    }
    /// @brief Whether the sizes agree: a film something can be written from.
    bool wellFormed() const {
        return width > 0 && height > 0 && !channels.empty() &&
               values.size() == static_cast<std::size_t>(width) * height * channels.size();
    }

    /// @brief Bytes of a w x h film of `channels` floats a pixel, computed without overflow.
    static std::uint64_t bytesFor(int w, int h, int channels = 4) {
        return std::uint64_t(w) * std::uint64_t(h) * std::uint64_t(channels) * sizeof(float);
    }

    float* pixel(int i, int j) { return &values[(static_cast<std::size_t>(j) * width + i) * channels.size()]; }
    const float* pixel(int i, int j) const {
        return &values[(static_cast<std::size_t>(j) * width + i) * channels.size()];
    }
};

}  // namespace vdbmarch
