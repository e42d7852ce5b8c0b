#include "vdbmarch/engine/medium/Medium.h"

#include <algorithm>

#include "vdbmarch/engine/RenderSettings.h"

namespace vdbmarch {

Medium Medium::fromSpec(const MediumSpec& spec) {
    Medium m;
    m.densityScale = spec.density_scale;
    m.sigmaT = spec.sigma_a + spec.sigma_s;
    m.sigmaTMin = minComponent(m.sigmaT);
    for (int c = 0; c < 3; ++c) m.albedo[c] = m.sigmaT[c] > 0 ? spec.sigma_s[c] / m.sigmaT[c] : 0.0;
    m.g = spec.g;
    return m;
}

}  // namespace vdbmarch
