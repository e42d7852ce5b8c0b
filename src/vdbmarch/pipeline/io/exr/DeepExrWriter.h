#pragma once
/// @file DeepExrWriter.h
/// `--deep`: model.md §9's deep samples streamed into a deep scanline OpenEXR as the
/// renderer hands over each band of rows (channels R, G, B, A, Z, ZBack, 32-bit float,
/// premultiplied), so that a frame's deep buffer is one band, never the whole frame.
#include <memory>
#include <string>
#include <vector>

#include "vdbmarch/engine/film/DeepBand.h"
#include "vdbmarch/pipeline/io/exr/ExrWriter.h"


namespace vdbmarch {

/// @brief The deep file's compression for the flat file's `name`: OpenEXR 3.1's deep files
/// take none, rle or zips only; any other becomes zips.
std::string deepCompressionFor(const std::string& name);

class DeepExrWriter {
public:
    /// @brief Opens `path` (a temporary; messages name `shownPath`) for the window
    /// [x, x + width) × [y, y + height) of a fullWidth × fullHeight frame; outputError if it cannot.
    DeepExrWriter(const std::string& path, const std::string& shownPath, int x, int y, int width, int height,
                  int fullWidth, int fullHeight, const std::string& compression, const ExrMetadata& metadata,
                  double deepOpacity);
    ~DeepExrWriter();
    DeepExrWriter(const DeepExrWriter&) = delete;
    DeepExrWriter& operator=(const DeepExrWriter&) = delete;

    /// @brief The next band of rows (top to bottom, covering the window once); outputError on failure.
    void write(const DeepBand& band);
    /// @brief Closes the file once every row is written and it reads back complete;
    /// outputError otherwise.
    void finish();

    std::uint64_t samples() const { return mSamples; }

private:
    struct File;  // OpenEXR's deep scanline output file, kept out of this header
    std::unique_ptr<File> mFile;
    std::string mShownPath, mPath;
    int mX, mY, mWidth, mHeight, mFullWidth, mFullHeight, mNextRow;
    std::uint64_t mSamples = 0;
    std::vector<unsigned int> mCounts;
    std::vector<char*> mPointers;
};

}  // namespace vdbmarch
