#pragma once
/// @file Extinction.h
/// What σt does over one camera step and along a shadow ray, as a type chosen once per
/// frame: `GreyExtinction` takes one exp() for all three channels where σt is grey,
/// `RgbExtinction` one per channel. Both give the same bits for a grey σt; the grey one
/// is only faster.
#include <cmath>

#include "vdbmarch/engine/medium/Medium.h"

namespace vdbmarch {

/// One step of length h through density d: σt·d, the absorbed fraction 1 − e^−τ and the
/// kept one e^−τ, τ = σt·d·h, per channel.
struct StepOptics {
    Rgb sigma, absorbed, kept;
};

struct GreyExtinction {
    static StepOptics step(const Medium& m, double d, double h) {
        const double s = m.sigmaT.x * d, tau = s * h;
        return {Rgb(s), Rgb(-std::expm1(-tau)), Rgb(std::exp(-tau))};
    }
    /// T_l = e^−σt·τ_l of an optical depth per unit σt.
    static Rgb transmittance(const Medium& m, double depth) { return Rgb(std::exp(-m.sigmaT.x * depth)); }
};

struct RgbExtinction {
    static StepOptics step(const Medium& m, double d, double h) {
        StepOptics o;
        for (int c = 0; c < 3; ++c) {
            const double s = m.sigmaT[c] * d, tau = s * h;
            o.sigma[c] = s;
            o.absorbed[c] = -std::expm1(-tau);
            o.kept[c] = std::exp(-tau);
        }
        return o;
    }
    static Rgb transmittance(const Medium& m, double depth) {
        return Rgb(std::exp(-m.sigmaT.x * depth), std::exp(-m.sigmaT.y * depth), std::exp(-m.sigmaT.z * depth));
    }
};

}  // namespace vdbmarch
