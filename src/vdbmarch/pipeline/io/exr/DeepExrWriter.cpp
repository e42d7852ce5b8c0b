#include "vdbmarch/pipeline/io/exr/DeepExrWriter.h"

#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfFloatAttribute.h>
#include <ImfPartType.h>
#include <fmt/format.h>

#include <cstddef>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/exr/ExrCheck.h"
#include "vdbmarch/pipeline/io/exr/ExrHeader.h"
#include "vdbmarch/pipeline/io/exr/ExrLibrary.h"

namespace vdbmarch {
namespace {

struct Field {
    const char* name;
    std::size_t offset;
};
// The channels, each a field of DeepSample.
const Field kFields[] = {{"R", offsetof(DeepSample, r)}, {"G", offsetof(DeepSample, g)},
                         {"B", offsetof(DeepSample, b)}, {"A", offsetof(DeepSample, a)},
                         {"Z", offsetof(DeepSample, z)}, {"ZBack", offsetof(DeepSample, zBack)}};

}  // namespace

struct DeepExrWriter::File {
    Imf::DeepScanLineOutputFile out;
    File(const char* path, const Imf::Header& header) : out(path, header) {}
};

std::string deepCompressionFor(const std::string& name) {
    return name == "none" || name == "rle" ? name : "zips";
}

DeepExrWriter::DeepExrWriter(const std::string& path, const std::string& shownPath, int x, int y, int width,
                             int height, int fullWidth, int fullHeight, const std::string& compression,
                             const ExrMetadata& metadata, double deepOpacity)
    : mShownPath(shownPath), mPath(path), mX(x), mY(y), mWidth(width), mHeight(height), mFullWidth(fullWidth),
      mFullHeight(fullHeight), mNextRow(y) {
    useExrThreads();
    try {
        Imf::Header header = vdbmarchHeader({x, y, width, height, fullWidth, fullHeight},
                                            exrCompressionOf(deepCompressionFor(compression)), metadata);
        header.setType(Imf::DEEPSCANLINE);
        for (const Field& f : kFields) header.channels().insert(f.name, Imf::Channel(Imf::FLOAT));
        header.insert("vdbmarch:deepOpacity", Imf::FloatAttribute(float(deepOpacity)));
        mFile = std::make_unique<File>(path.c_str(), header);
    } catch (const std::exception& e) {
        throw outputError("cannot write '" + shownPath + "': " + exrMessage(e.what(), path, shownPath));
    }
}

DeepExrWriter::~DeepExrWriter() = default;

void DeepExrWriter::write(const DeepBand& band) {
    if (!mFile || band.y != mNextRow || band.x != mX || band.width != mWidth || band.rows <= 0 ||
        band.y + band.rows > mY + mHeight)
        throw Error(ErrorKind::Other, fmt::format("cannot write '{}': deep rows [{}, {}) out of order", mShownPath,
                                                  band.y, band.y + band.rows));
    const std::size_t pixels = std::size_t(band.width) * std::size_t(band.rows);
    mCounts.assign(band.counts.begin(), band.counts.end());
    // OpenEXR addresses slices by absolute pixel (x, y): shift each base to the band.
    const std::ptrdiff_t origin = std::ptrdiff_t(band.y) * band.width + band.x;
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(mCounts.data()) - origin * std::ptrdiff_t(sizeof(unsigned)),
                                         sizeof(unsigned), sizeof(unsigned) * std::size_t(band.width)));
    mPointers.assign(pixels * std::size(kFields), nullptr);
    std::size_t next = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
        if (band.counts[p] == 0) continue;  // no samples: OpenEXR reads no pointer
        char* sample = reinterpret_cast<char*>(const_cast<DeepSample*>(band.samples.data() + next));
        for (std::size_t f = 0; f < std::size(kFields); ++f) mPointers[f * pixels + p] = sample + kFields[f].offset;
        next += band.counts[p];
    }
    for (std::size_t f = 0; f < std::size(kFields); ++f)
        fb.insert(kFields[f].name,
                  Imf::DeepSlice(Imf::FLOAT,
                                 reinterpret_cast<char*>(mPointers.data() + f * pixels) - origin * std::ptrdiff_t(sizeof(char*)),
                                 sizeof(char*), sizeof(char*) * std::size_t(band.width), sizeof(DeepSample)));
    try {
        mFile->out.setFrameBuffer(fb);
        mFile->out.writePixels(band.rows);
    } catch (const std::exception& e) {
        throw outputError("cannot write '" + mShownPath + "': " + exrMessage(e.what(), mPath, mShownPath));
    }
    mNextRow += band.rows;
    mSamples += next;
}

void DeepExrWriter::finish() {
    if (mNextRow != mY + mHeight)
        throw Error(ErrorKind::Other, fmt::format("cannot write '{}': {} of its {} rows were rendered", mShownPath,
                                                  mNextRow - mY, mHeight));
    // The destructor writes the line offset table and swallows its own errors (a full
    // disk): the file is read back before it may be committed.
    mFile.reset();
    if (!isCompleteDeepExr(mPath, {mX, mY, mWidth, mHeight, mFullWidth, mFullHeight, {}}))
        throw outputError("cannot write '" + mShownPath + "': the deep file did not read back complete");
}

}  // namespace vdbmarch
