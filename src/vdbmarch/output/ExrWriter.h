#pragma once
/// @file ExrWriter.h
/// The film's final destination: a linear RGBA OpenEXR carrying the scene it came from.
#include "vdbmarch/film/Image.h"

#include <array>
#include <string>
#include <vector>

namespace vdbmarch {

struct ExrOptions {
    bool half = false;                ///< 16-bit half channels instead of 32-bit float
    std::string compression = "zip";  ///< one of exrCompressionNames()
};

inline constexpr std::array<float, 16> kIdentity4x4 = {1, 0, 0, 0, 0, 1, 0, 0,
                                                       0, 0, 1, 0, 0, 0, 0, 1};

struct ExrMetadata {
    std::string sceneJson;  ///< the resolved scene, stored as "vdbmarch:scene"
    /// OpenEXR's row-vector convention (p' = p * M), stored row-major.
    std::array<float, 16> worldToCamera = kIdentity4x4;
    std::array<float, 16> worldToNDC = kIdentity4x4;  ///< same convention
    double renderSeconds = 0;  ///< wall time, stored as "vdbmarch:renderSeconds"
};

/// @brief The compression names OpenEXR supports, in its own order.
const std::vector<std::string>& exrCompressionNames();

/// @brief Throws usageError unless `name` is one of exrCompressionNames().
void validateExrCompression(const std::string& name);

/// @brief Writes `image` to `path` as linear, premultiplied R,G,B,A with vdbmarch's
/// metadata; throws usageError for a bad compression, outputError when writing fails.
/// @note Writes `path` directly; wrap it in a PendingFile for an atomic output.
void writeExr(const std::string& path, const Image& image, const ExrOptions& options,
              const ExrMetadata& metadata);

}  // namespace vdbmarch
