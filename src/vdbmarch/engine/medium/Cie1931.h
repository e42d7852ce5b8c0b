#pragma once
/// @file Cie1931.h
/// The CIE 1931 2° colour-matching functions at 5 nm, 360–830 nm: data/cie's table,
/// compiled in at configure time (data/cie/PROVENANCE.md says where it comes from).

namespace vdbmarch {

struct CmfRow {
    double nm, x, y, z;  ///< wavelength and x̄, ȳ, z̄ there
};

extern const CmfRow kCie1931[];
extern const int kCie1931Rows;

}  // namespace vdbmarch
