#include "vdbmarch/engine/film/PixelWindow.h"

#include "vdbmarch/engine/EngineError.h"

#include <fmt/format.h>

#include <cstdint>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {
PixelWindow WindowRequest::resolve(int width, int height) const {
    switch (kind) {
        case Kind::Full:
            return {0, 0, width, height};
        case Kind::Crop:
            if (crop.x1 > width || crop.y1 > height)
                throw EngineError(ErrorKind::Usage, EngineProblem::CropOutsideFrame,
                                  fmt::format("{},{},{},{}: outside the {}x{} frame", crop.x0, crop.y0, crop.x1,
                                              crop.y1, width, height));
            return crop;
        case Kind::Tile:
            if (tiles > height)
                throw EngineError(ErrorKind::Usage, EngineProblem::TilesOverRows,
                                  fmt::format("{}/{}: more tiles than the frame's {} rows", tile, tiles, height));
            return {0, int(std::int64_t(tile) * height / tiles), width, int(std::int64_t(tile + 1) * height / tiles)};
    }
    return {0, 0, width, height};
}

}  // namespace vdbmarch
