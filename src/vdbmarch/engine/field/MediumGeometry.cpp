#include "vdbmarch/engine/field/MediumGeometry.h"

#include <fmt/format.h>

#include <limits>

#include "vdbmarch/core/Saturating.h"

namespace vdbmarch {

void MediumGeometry::setSupport(Interpolation interp) {
    interpolation = interp;
    const double pad = interp == Interpolation::Trilinear ? 1.0 : 0.5;
    for (int i = 0; i < 3; ++i) {
        boxLo[i] = activeLo[i] - pad;
        boxHi[i] = activeHi[i] + pad;
    }
}

void MediumGeometry::worldBounds(Vec3& lo, Vec3& hi) const {
    lo = Vec3(1e300);
    hi = Vec3(-1e300);
    for (int c = 0; c < 8; ++c) {
        const Vec3 p((c & 1) ? boxHi.x : boxLo.x, (c & 2) ? boxHi.y : boxLo.y, (c & 4) ? boxHi.z : boxLo.z);
        const Vec3 w = indexToWorld.apply(p);
        lo = vmin(lo, w);
        hi = vmax(hi, w);
    }
}

std::array<std::int64_t, 3> MediumGeometry::latticeLo() const {
    return {std::int64_t(activeLo[0]) - 1, std::int64_t(activeLo[1]) - 1, std::int64_t(activeLo[2]) - 1};
}

std::array<std::int64_t, 3> MediumGeometry::latticeDims() const {
    std::array<std::int64_t, 3> d{};
    for (int i = 0; i < 3; ++i) d[i] = std::int64_t(activeHi[i]) - std::int64_t(activeLo[i]) + 3;
    return d;
}

std::uint64_t MediumGeometry::densePointCount() const {
    std::uint64_t n = 1;
    for (const std::int64_t d : latticeDims()) n = saturatingMul(n, d > 0 ? std::uint64_t(d) : 0);
    return n;
}

std::string MediumGeometry::indexRangeProblem() const {
    constexpr std::int64_t lowest = std::int64_t(std::numeric_limits<int>::min()) + kIndexMargin;
    constexpr std::int64_t highest = std::int64_t(std::numeric_limits<int>::max()) - kIndexMargin;
    for (int i = 0; i < 3; ++i)
        if (activeLo[i] < lowest || activeHi[i] > highest)
            return fmt::format("active {} index range [{}, {}] comes within {} voxels of the 32-bit index limits "
                               "[{}, {}]", "xyz"[i], activeLo[i], activeHi[i], kIndexMargin,
                               std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
    return {};
}

}  // namespace vdbmarch
