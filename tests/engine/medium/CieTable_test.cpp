/// @file CieTable_test.cpp
/// The CIE 1931 table the blackbody colours come from, pinned (issue #24 item 4): the
/// shipped 5 nm file and the tests' 1 nm reference by their SHA-256 (a change to either
/// must be deliberate: update the sum here and data/cie/PROVENANCE.md together), and each
/// of the 95 rows compiled in (from the shipped file, at configure time) equal to the 1 nm
/// reference's row at that wavelength, so the coarse table is a subset of the fine one.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "support/ReferenceBlackbody.h"
#include "vdbmarch/engine/medium/Cie1931.h"

namespace vdbmarch {
namespace {

/// sha256sum's digest of `path` (coreutils: an implementation apart from ours).
std::string sha256(const std::string& path) {
    std::FILE* p = ::popen(("sha256sum '" + path + "'").c_str(), "r");
    if (!p) return "";
    char digest[65] = {};
    const bool ok = std::fscanf(p, "%64s", digest) == 1;
    ::pclose(p);
    return ok ? digest : "";
}

const std::string kSource = VDBMARCH_SOURCE_DIR;

TEST(CieTable, TheShippedAndReferenceFilesArePinned) {
    EXPECT_EQ(sha256(kSource + "/data/cie/cie1931_2deg_5nm.csv"),
              "6d7acaacba7ef04be38d7ed4b5775d62cd72daeffd30ba880c4e5881ea4c6523");
    EXPECT_EQ(sha256(kSource + "/tests/engine/medium/data/cie1931_2deg_1nm.csv"),
              "9ded3d38306952bb048af1fedd38de3d5bdadbeea2e35915a7c36c009b62f17f");
}

TEST(CieTable, EveryCompiledRowIsTheReferencesRowAtThatWavelength) {
    const std::vector<test::Row> fine = test::cie1nm();
    ASSERT_EQ(fine.size(), 471u);  // 360–830 nm at 1 nm
    ASSERT_EQ(kCie1931Rows, 95);   // 360–830 nm at 5 nm
    for (int i = 0; i < kCie1931Rows; ++i) {
        const CmfRow& r = kCie1931[i];
        EXPECT_EQ(r.nm, 360.0 + 5 * i);
        const test::Row& f = fine[std::size_t(5 * i)];
        ASSERT_EQ(f.nm, r.nm);
        EXPECT_EQ(r.x, f.x) << r.nm << " nm";
        EXPECT_EQ(r.y, f.y) << r.nm << " nm";
        EXPECT_EQ(r.z, f.z) << r.nm << " nm";
    }
}

}  // namespace
}  // namespace vdbmarch
