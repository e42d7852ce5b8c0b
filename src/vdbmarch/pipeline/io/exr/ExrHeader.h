#pragma once
/// @file ExrHeader.h
/// The header every EXR vdbmarch writes carries, flat or deep: the frame as display
/// window and the pixels held as data window, compression, Software, capDate, the scene,
/// the camera matrices, chromaticities and the layers' meanings (model.md §9). Channels
/// and the render time are the writer's.
#include <ImfCompression.h>
#include <ImfHeader.h>

#include "vdbmarch/pipeline/io/exr/ExrWriter.h"

namespace vdbmarch {

/// Data window [x, x + width) × [y, y + height) of a fullWidth × fullHeight frame.
struct ExrWindow {
    int x = 0, y = 0, width = 0, height = 0, fullWidth = 0, fullHeight = 0;
};

Imf::Header vdbmarchHeader(const ExrWindow& window, Imf::Compression compression, const ExrMetadata& metadata);

}  // namespace vdbmarch
