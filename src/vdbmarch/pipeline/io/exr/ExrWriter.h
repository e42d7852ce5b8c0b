#pragma once
/// @file ExrWriter.h
/// The film's final destination: a linear RGBA OpenEXR carrying the scene it came from.
#include "vdbmarch/engine/film/Image.h"

#include <array>
#include <cstdint>
#include <string>
#include <utility>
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
    bool emptyMedium = false;  ///< the grid was empty: stored as "vdbmarch:medium" = "empty"
    /// model.md §9's layers the image holds, in order, each with what it means: stored as
    /// "vdbmarch:layers" (their names, space-separated) and "vdbmarch:layer.<name>".
    std::vector<std::pair<std::string, std::string>> layers;
};

/// @brief The pixel type of channel `name` in a file written with `options`: Z is 32-bit
/// float always (model.md §9), the others half with --half.
bool isHalfChannel(const std::string& name, const ExrOptions& options);

/// @brief The compression names OpenEXR supports, in its own order.
const std::vector<std::string>& exrCompressionNames();

/// @brief Throws usageError unless `name` is one of exrCompressionNames().
void validateExrCompression(const std::string& name);

/// @brief Whether `path` ends in ".exr" (any case): the only format of the linear output.
bool hasExrExtension(const std::string& path);

/// @brief Bytes writing a width x height EXR of `channels` channels may allocate beyond the
/// film: a whole-frame copy in the file's channel type (half is converted a band at a
/// time: an upper bound).
std::uint64_t exrWriteBytes(int width, int height, const ExrOptions& options, int channels = 4);

/// @brief Writes every channel of `image` to `path` under its name (the beauty: linear,
/// premultiplied R,G,B,A), with vdbmarch's metadata; throws usageError for a bad
/// compression, outputError when writing fails.
/// Messages name `shownPath` (default: `path`), e.g. the target of a hidden temporary.
/// @note Writes `path` directly; wrap it in a PendingFile for an atomic output.
void writeExr(const std::string& path, const Image& image, const ExrOptions& options,
              const ExrMetadata& metadata, const std::string& shownPath = {});

}  // namespace vdbmarch
