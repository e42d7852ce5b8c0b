#pragma once
/// @file ExrInputStream.h
/// OpenEXR reads vdbmarch's inputs (tiles, existing targets) through the file guard: the
/// file is opened once, as a regular file without blocking, and OpenEXR reads that
/// descriptor, so a FIFO or a device put in a file's place is refused, never waited on.
#include "vdbmarch/pipeline/io/GuardedFile.h"

#include <ImfIO.h>

#include <stdexcept>
#include <string>

namespace vdbmarch {

class ExrInputStream : public Imf::IStream {
public:
    /// @brief `file` must stay open while the stream is used.
    ExrInputStream(GuardedInput& file, const std::string& path) : Imf::IStream(path.c_str()), mFile(file) {}

    bool read(char c[], int n) override {
        if (n < 0 || !mFile.readAt(mPos, c, std::size_t(n)))
            throw std::runtime_error(std::string(fileName()) + ": " + mFile.problem());
        mPos += std::uint64_t(n);
        return mPos < mFile.size();
    }
    uint64_t tellg() override { return mPos; }
    void seekg(uint64_t pos) override { mPos = pos; }

private:
    GuardedInput& mFile;
    std::uint64_t mPos = 0;
};

}  // namespace vdbmarch
