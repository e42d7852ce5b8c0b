#pragma once
/// @file FrameKind.h
/// What a frame knows before its first pixel and the kernel must not ask per sample, as
/// types: whether model.md §8's grid terms join the step, whether σt is grey (Extinction.h),
/// and where the steps go besides the beauty (StepSinks.h). frame/KernelChoice.h picks one
/// per frame; the shadow estimator and the light cache are the kernel's other arguments.
#include <type_traits>

#include "vdbmarch/engine/film/StepSinks.h"
#include "vdbmarch/engine/medium/Extinction.h"

namespace vdbmarch {

template <bool Terms, class ExtinctionT, class SinkT>
struct FrameKind {
    static constexpr bool kTerms = Terms;
    using Extinction = ExtinctionT;
    using Sink = SinkT;
    static constexpr bool kLayers = std::is_same_v<SinkT, LayerSink> || std::is_same_v<SinkT, LayerDeepSink>;
    static constexpr bool kDeep = std::is_same_v<SinkT, DeepSink> || std::is_same_v<SinkT, LayerDeepSink>;
};

/// Any σt, no grid terms, the beauty alone: what a test that builds a marcher by hand wants.
using PlainFrame = FrameKind<false, RgbExtinction, NoSink>;

}  // namespace vdbmarch
