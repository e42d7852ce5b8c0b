#include "vdbmarch/engine/Options.h"

namespace vdbmarch {

const char* toString(Traversal t) {
    switch (t) {
        case Traversal::Auto: return "auto";
        case Traversal::Hdda: return "hdda";
        case Traversal::Dda: return "dda";
    }
    return "?";
}

const char* toString(Interpolation i) {
    switch (i) {
        case Interpolation::Trilinear: return "trilinear";
        case Interpolation::Nearest: return "nearest";
    }
    return "?";
}

const char* toString(ShadowEstimator e) {
    switch (e) {
        case ShadowEstimator::Exact: return "exact";
        case ShadowEstimator::Lattice: return "lattice";
    }
    return "?";
}

const char* toString(LightCacheMode m) {
    switch (m) {
        case LightCacheMode::Auto: return "auto";
        case LightCacheMode::On: return "on";
        case LightCacheMode::Off: return "off";
    }
    return "?";
}

const char* toString(BlackbodyMode m) {
    switch (m) {
        case BlackbodyMode::Normalized: return "normalized";
        case BlackbodyMode::Physical: return "physical";
    }
    return "?";
}

}  // namespace vdbmarch
