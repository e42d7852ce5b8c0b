#pragma once
/// @file ExrPixels.h
/// A render's R, G, B as OpenEXR itself reads them, and a render through the binary that
/// returns them: the independent reading behind the closed-form tests of tests/cli.
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>

#include <string>
#include <vector>

#include "cli/CliTestSupport.h"

namespace vdbmarch::test {

/// @brief The R, G, B floats of an EXR, row by row, as OpenEXR reads them.
inline std::vector<float> rgbOf(const std::string& exr) {
    Imf::InputFile in(exr.c_str());
    const Imath::Box2i dw = in.header().dataWindow();
    const std::size_t w = std::size_t(dw.max.x - dw.min.x + 1), h = std::size_t(dw.max.y - dw.min.y + 1);
    std::vector<float> out(w * h * 3);
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c)
        fb.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(out.data() + c - (dw.min.x + dw.min.y * w) * 3),
                                       sizeof(float) * 3, sizeof(float) * 3 * w));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    return out;
}

/// @brief Runs `vdbmarch render ARGS -o TMP.exr`, expecting exit 0, and returns its R, G, B
/// (stderr in *err when given).
inline std::vector<float> renderRgb(const std::string& args, std::string* err = nullptr) {
    CliScratch dir;
    const std::string exr = dir.file("o.exr");
    std::string e;
    EXPECT_EQ(runCli("render " + args + " -o " + q(exr), nullptr, &e), 0) << e;
    if (err) *err = e;
    return rgbOf(exr);
}

}  // namespace vdbmarch::test
