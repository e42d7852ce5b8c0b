#pragma once
/// @file ReferenceBlackbody.h
/// The blackbody colour of model.md §8 computed for the tests from first principles:
/// Planck's law from h, c and k_B, Simpson's rule over the CIE's full 1 nm table
/// (tests/engine/medium/data; the engine sums the 5 nm one), and the XYZ → Rec.709 matrix
/// derived from the primaries' and D65's chromaticities (the engine has IEC 61966-2-1's).
#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch::test {

struct Row {
    double nm, x, y, z;
};

inline std::vector<Row> cie1nm() {
    std::ifstream in(std::string(VDBMARCH_SOURCE_DIR) + "/tests/engine/medium/data/cie1931_2deg_1nm.csv");
    std::vector<Row> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream s(line);
        Row r{};
        s >> r.nm >> r.x >> r.y >> r.z;
        rows.push_back(r);
    }
    return rows;
}

using Mat3 = std::array<std::array<long double, 3>, 3>;

inline Mat3 inverse(const Mat3& m) {
    const long double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                            m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                            m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    Mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            const int a = (j + 1) % 3, b = (j + 2) % 3, c = (i + 1) % 3, d = (i + 2) % 3;
            r[i][j] = (m[a][c] * m[b][d] - m[a][d] * m[b][c]) / det;
        }
    return r;
}

/// Rec.709 RGB → XYZ from the primaries and the white point: columns are the primaries'
/// XYZ (Y = 1) scaled so that RGB = 1 is D65 with Y = 1.
inline Mat3 rgbToXyz() {
    const long double xy[3][2] = {{0.64L, 0.33L}, {0.30L, 0.60L}, {0.15L, 0.06L}};
    const long double wx = 0.3127L, wy = 0.3290L;
    Mat3 p;
    for (int c = 0; c < 3; ++c) {
        p[0][c] = xy[c][0] / xy[c][1];
        p[1][c] = 1;
        p[2][c] = (1 - xy[c][0] - xy[c][1]) / xy[c][1];
    }
    const long double w[3] = {wx / wy, 1, (1 - wx - wy) / wy};
    const Mat3 pi = inverse(p);
    for (int c = 0; c < 3; ++c) {
        const long double s = pi[c][0] * w[0] + pi[c][1] * w[1] + pi[c][2] * w[2];
        for (int r = 0; r < 3; ++r) p[r][c] *= s;
    }
    return p;
}

/// XYZ of Planck's law at `kelvin` (any scale), by Simpson's rule at 1 nm.
inline std::array<long double, 3> planckXyz(double kelvin, double c2 = 0) {
    const long double h = 6.62607015e-34L, c = 299792458.0L, k = 1.380649e-23L;
    const long double second = c2 > 0 ? c2 : h * c / k;
    static const std::vector<Row> rows = cie1nm();
    std::array<long double, 3> xyz{0, 0, 0};
    for (std::size_t i = 0; i < rows.size(); ++i) {
        const long double lambda = rows[i].nm * 1e-9L;
        const long double p = 1 / (std::pow(lambda, 5) * std::expm1(second / (lambda * kelvin)));
        const long double w = (i == 0 || i + 1 == rows.size()) ? 1 : (i % 2 ? 4 : 2);
        xyz[0] += w * p * rows[i].x;
        xyz[1] += w * p * rows[i].y;
        xyz[2] += w * p * rows[i].z;
    }
    return xyz;
}

/// @brief model.md §8's normalised blackbody colour, computed as above.
inline Rgb reference(double kelvin) {
    const std::array<long double, 3> xyz = planckXyz(kelvin);
    const Mat3 m = inverse(rgbToXyz());
    Rgb out;
    for (int c = 0; c < 3; ++c)
        out[c] = double(std::max(0.0L, (m[c][0] * xyz[0] + m[c][1] * xyz[1] + m[c][2] * xyz[2]) / xyz[1]));
    return out;
}

}  // namespace vdbmarch::test
