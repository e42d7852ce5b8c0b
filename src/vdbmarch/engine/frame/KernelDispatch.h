#pragma once
/// @file KernelDispatch.h
/// renderTilesWith's body (KernelChoice.h), for the files of frame/kernels/ only: each
/// instantiates it for a sink and the field types it includes.
#include <type_traits>

#include "vdbmarch/engine/frame/KernelChoice.h"
#include "vdbmarch/engine/frame/TileLoop.h"
#include "vdbmarch/engine/integrator/RayMarcher.h"

namespace vdbmarch {

template <class SinkT, class FieldT>
void renderTilesWith(const FieldT& field, const TileFrame& frame, Image& image, RenderStats& stats) {
    const MarchParams& params = frame.params;
    const double deepOpacity = std::is_same_v<SinkT, NoSink> || std::is_same_v<SinkT, LayerSink>
                                   ? 0.0
                                   : frame.options.deepOpacity;
    auto tiles = [&](auto kind, auto estimator, auto cached) {
        using Marcher = RayMarcher<FieldT, decltype(estimator)::value, decltype(cached)::value, decltype(kind)>;
        renderTiles([&] { return Marcher(field, params, frame.lightCache, deepOpacity); }, params, deepOpacity,
                    frame.camera, frame.spp, frame.options, image, stats);
    };
    auto shadows = [&](auto kind) {
        using Exact = std::integral_constant<ShadowEstimator, ShadowEstimator::Exact>;
        using Lattice = std::integral_constant<ShadowEstimator, ShadowEstimator::Lattice>;
        if (frame.lightCache) tiles(kind, Exact{}, std::true_type{});
        else if (params.shadowEstimator == ShadowEstimator::Lattice) tiles(kind, Lattice{}, std::false_type{});
        else tiles(kind, Exact{}, std::false_type{});
    };
    // Grey extinction only speeds up the beauty's kernels: frames that keep layers or deep
    // samples take the RGB kernel for a grey σt too (the same bits: Extinction.h), which
    // spares 36 of the 96 kernels' compile time.
    const bool terms = params.medium.terms != nullptr, grey = std::is_same_v<SinkT, NoSink> && params.medium.grey();
    if constexpr (std::is_same_v<SinkT, NoSink>) {
        if (terms && grey) return shadows(FrameKind<true, GreyExtinction, SinkT>{});
        if (grey) return shadows(FrameKind<false, GreyExtinction, SinkT>{});
    }
    if (terms) shadows(FrameKind<true, RgbExtinction, SinkT>{});
    else shadows(FrameKind<false, RgbExtinction, SinkT>{});
}

}  // namespace vdbmarch

/// The kernels of one sink over one field type (its header included before this one).
#define VDBMARCH_KERNELS(SinkT, FieldT)                                                                         \
    template void vdbmarch::renderTilesWith<vdbmarch::SinkT, vdbmarch::FieldT>(                                \
        const vdbmarch::FieldT&, const vdbmarch::TileFrame&, vdbmarch::Image&, vdbmarch::RenderStats&)
