#include "vdbmarch/output/ExrCheck.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <memory>
#include <vector>

namespace vdbmarch {

bool isCompleteExr(const std::string& path, const ExrWindows& w) {
    try {
        auto in = OIIO::ImageInput::open(path);
        if (!in) {
            OIIO::geterror();  // clear OIIO's per-thread message
            return false;
        }
        const OIIO::ImageSpec& spec = in->spec();
        if (std::string(in->format_name()) != "openexr" || spec.width <= 0 || spec.height <= 0) return false;
        if (spec.x != w.x || spec.y != w.y || spec.width != w.width || spec.height != w.height || spec.full_x != 0 ||
            spec.full_y != 0 || spec.full_width != w.fullWidth || spec.full_height != w.fullHeight)
            return false;
        // A band of rows at a time: a header may claim any size.
        constexpr int kRows = 64;
        std::vector<float> band(std::size_t(spec.width) * kRows * spec.nchannels);
        for (int y = spec.y; y < spec.y + spec.height; y += kRows) {
            const int end = std::min(y + kRows, spec.y + spec.height);
            if (!in->read_scanlines(0, 0, y, end, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, band.data())) {
                in->geterror();
                return false;
            }
        }
        return true;
    } catch (...) {
        return false;
    }
}

std::string exrSceneJson(const std::string& path) {
    try {
        auto in = OIIO::ImageInput::open(path);
        if (!in) {
            OIIO::geterror();
            return "";
        }
        return in->spec().get_string_attribute("vdbmarch:scene");
    } catch (...) {
        return "";
    }
}

}  // namespace vdbmarch
