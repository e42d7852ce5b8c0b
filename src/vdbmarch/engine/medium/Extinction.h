#pragma once
/// @file Extinction.h
/// What σt does over one camera step and along a shadow ray, as a type chosen once per
/// frame: `GreyExtinction` takes one exponential for all three channels where σt is grey,
/// `RgbExtinction` one per channel. Both give the same bits for a grey σt; the grey one
/// is only faster. The exponentials are the project's own (core/ExpNeg.h): the same
/// bits on every x86-64 CPU.
#include "vdbmarch/core/ExpNeg.h"
#include "vdbmarch/engine/medium/Medium.h"

namespace vdbmarch {

/// One step of length h through density d: σt·d, the absorbed fraction 1 − e^−τ and the
/// kept one e^−τ, τ = σt·d·h, per channel.
struct StepOptics {
    Rgb sigma, absorbed, kept;
};

struct GreyExtinction {
    /// Channels of σt that differ: the batched steps (BatchedSteps.h) form this many.
    static constexpr int kChannels = 1;
    static StepOptics step(const Medium& m, double d, double h) {
        const double s = m.sigmaT.x * d, tau = s * h;
        const KeptAbsorbed e = keptAndAbsorbed(tau);
        return {Rgb(s), Rgb(e.absorbed), Rgb(e.kept)};
    }
    /// T_l = e^−σt·τ_l of an optical depth per unit σt.
    static Rgb transmittance(const Medium& m, double depth) { return Rgb(expNeg(m.sigmaT.x * depth)); }
};

struct RgbExtinction {
    static constexpr int kChannels = 3;
    static StepOptics step(const Medium& m, double d, double h) {
        StepOptics o;
        for (int c = 0; c < 3; ++c) {
            const double s = m.sigmaT[c] * d, tau = s * h;
            const KeptAbsorbed e = keptAndAbsorbed(tau);
            o.sigma[c] = s;
            o.absorbed[c] = e.absorbed;
            o.kept[c] = e.kept;
        }
        return o;
    }
    static Rgb transmittance(const Medium& m, double depth) {
        return Rgb(expNeg(m.sigmaT.x * depth), expNeg(m.sigmaT.y * depth), expNeg(m.sigmaT.z * depth));
    }
};

}  // namespace vdbmarch
