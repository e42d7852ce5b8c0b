#pragma once
/// @file Options.h
/// The engine's choices of method, each resolved once per frame (engine/frame/FramePlan):
/// how rays find the medium, how density is interpolated, how shadow depth is estimated,
/// and whether the light cache stands in for shadow rays.
namespace vdbmarch {

enum class Traversal { Auto, Hdda, Dda };
enum class Interpolation { Trilinear, Nearest };
/// model.md §6: how a shadow ray's optical depth is estimated.
enum class ShadowEstimator { Exact, Lattice };
/// Option beyond model.md: the sparse light cache of docs/model.md, or a shadow ray per
/// sample; `auto` uses the cache where it costs fewer shadow rays than it saves.
enum class LightCacheMode { Auto, On, Off };
/// model.md §8: the blackbody colour with luminance 1 at every temperature, or times
/// (K / 1000)⁴ (hotter is brighter).
enum class BlackbodyMode { Normalized, Physical };

/// The names scene files and flags use (scene.md).
const char* toString(Traversal t);
const char* toString(Interpolation i);
const char* toString(ShadowEstimator e);
const char* toString(LightCacheMode m);
const char* toString(BlackbodyMode m);

}  // namespace vdbmarch
