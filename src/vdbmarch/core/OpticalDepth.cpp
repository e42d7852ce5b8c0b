#include "vdbmarch/core/OpticalDepth.h"

#include <fmt/format.h>

#include <cmath>

namespace vdbmarch {

OpticalDepthAcross opticalDepthAcross(double sigmaT, double densityScale, double mean, std::uint64_t activeVoxels,
                                      double voxelVolume) {
    OpticalDepthAcross d;
    d.across = std::cbrt(double(activeVoxels) * std::abs(voxelVolume));
    d.meanDensity = mean * densityScale;
    d.tau = sigmaT * d.meanDensity * d.across;
    return d;
}

std::string densityScaleAdvice(double densityScale, const OpticalDepthAcross& d) {
    if (!(d.tau > 50) && !(d.tau > 0 && d.tau < 0.05)) return "";
    return fmt::format("the medium is optically very {} for its size: tau ~ {:.3g} across it ({:.3g} world units at "
                       "mean density {:.3g}); --density-scale {:.3g} would give tau ~ 2",
                       d.tau > 50 ? "thick" : "thin", d.tau, d.across, d.meanDensity, densityScale * 2 / d.tau);
}

}  // namespace vdbmarch
