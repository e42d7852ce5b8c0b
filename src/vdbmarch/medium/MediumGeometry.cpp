#include "vdbmarch/medium/MediumGeometry.h"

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

std::uint64_t MediumGeometry::densePointCount() const {
    std::uint64_t n = 1;
    for (int i = 0; i < 3; ++i) n *= static_cast<std::uint64_t>(static_cast<std::int64_t>(activeHi[i]) - activeLo[i] + 3);
    return n;
}

}  // namespace vdbmarch
