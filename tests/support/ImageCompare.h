#pragma once
/// @file ImageCompare.h
/// Image statistics for render tests (outside checks compare statistics, not bits).
#include <cmath>

#include "vdbmarch/engine/film/Image.h"

namespace vdbmarch::test {

/// @brief RMS of the RGB difference over the RMS of the reference's RGB (alpha ignored).
inline double relativeRmse(const Image& a, const Image& ref) {
    double num = 0, den = 0;
    for (std::size_t i = 0; i < a.values.size(); ++i) {
        if (i % 4 == 3) continue;
        num += (a.values[i] - ref.values[i]) * double(a.values[i] - ref.values[i]);
        den += ref.values[i] * double(ref.values[i]);
    }
    return std::sqrt(num / den);
}

}  // namespace vdbmarch::test
