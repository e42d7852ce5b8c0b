#include "SceneFlagTable.h"

#include <tuple>

#include "vdbmarch/pipeline/scene/SceneCheck.h"
#include "vdbmarch/pipeline/scene/SceneFlags.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch::cli {

void SceneFlagTable::add(CLI::App& render) {
    addOne(render, "--grid", "grid name, or name[N] for repeated names (default: 'density', else the first "
                             "non-empty fog grid)");
    addOne(render, "--eye", "camera position X,Y,Z (default: frames the medium)");
    addOne(render, "--lookat", "point looked at X,Y,Z (default: centre of the medium)");
    addOne(render, "--up", "camera up X,Y,Z (default: 0,1,0)");
    addOne(render, "--fov", "horizontal field of view in degrees (default: 40)");
    addOne(render, "--res", "image size WxH (default: 640x360)");
    addMedium(render);
    addOne(render, "--g", "Henyey-Greenstein asymmetry in (-1, 1) (default: 0)");
    addOne(render, "--levelset", "refuse or fog: render a level-set grid as fog, converted with OpenVDB's "
                                 "sdfToFogVolume (0 outside, 1 inside, a ramp over the interior half of the band) "
                                 "(default: refuse)");
    addOne(render, "--emission-grid", "scalar grid of emission e (model.md §8), picked like --grid; the source is "
                                      "emission-scale * e * colour per world unit (default: none)");
    addOne(render, "--emission-scale", "multiplies the emission grid (default: 1)");
    addOne(render, "--emission-color", "emission colour R,G,B or one value, without a temperature grid (default: 1)");
    addOne(render, "--temperature-grid", "scalar grid giving the emission a blackbody colour; needs --emission-grid "
                                         "(default: none)");
    addOne(render, "--temperature-scale", "kelvin per unit of the temperature grid (default: 1000)");
    addOne(render, "--temperature-offset", "subtracted from the temperature grid before scaling (default: 0)");
    addOne(render, "--blackbody-mode", "normalized (luminance 1 at every temperature) or physical (times "
                                       "(K/1000)^4) (default: normalized)");
    addOne(render, "--color-grid", "colour of the scattering: a vec3 grid (e.g. Cd) or three scalar grids R,G,B "
                                   "(e.g. color_r,color_g,color_b); the rest is absorbed (default: none)");
    addOne(render, "--background", "background radiance R,G,B or one value (default: 0)");
    addOne(render, "--step", "camera-ray step in voxels of the smallest voxel edge (default: 0.5)");
    addOne(render, "--shadow-step", "shadow-ray step in voxels, lattice estimator only (default: 1)");
    addOne(render, "--shadow-estimator",
           "shadow optical depth: exact (per-cell Gauss-Legendre of the interpolant) or lattice (jittered "
           "steps of --shadow-step) (default: exact)");
    addOne(render, "--spp", "samples per pixel, stratified (default: 1)");
    addOne(render, "--seed", "jitter seed, an integer in [0, 2^32) (default: 0)");
    addOne(render, "--traversal", "auto, hdda or dda (default: auto)");
    addOne(render, "--interpolation", "trilinear or nearest (default: trilinear)");
    addOne(render, "--min-transmittance", "early termination threshold, 0 disables (default: 1e-4)");
    addOne(render, "--light-cache",
           "option beyond the model: auto, on or off (default: auto): exact shadow depth per light cached on a "
           "sparse lattice, coarse where light varies slowly, instead of a shadow ray per sample; auto uses it "
           "when it traces fewer shadow rays than it saves (see docs/model.md)");
    render.add_option("--light", mLights,
                      "directional light X,Y,Z,R,G,B or X,Y,Z,E (toward the light); repeatable, replaces the "
                      "default light normalize(0.3,0.8,0.52) with irradiance 3")
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    render.add_option("--point-light", mPointLights,
                      "point light X,Y,Z,R,G,B or X,Y,Z,I: world position and radiant intensity in W/sr, lighting "
                      "I/r^2 (r at least half a voxel); repeatable, with --light replaces the default light (the "
                      "--light lights first, then these)")
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

void SceneFlagTable::addMedium(CLI::App& app) {
    addOne(app, "--sigma-a", "absorption R,G,B or one value, 1/world unit per unit density (default: 0)");
    addOne(app, "--sigma-s", "scattering R,G,B or one value, 1/world unit per unit density (default: 1)");
    addOne(app, "--density-scale", "multiplies the density (default: 1)");
}

void SceneFlagTable::applyMedium(const CLI::App& app, Scene& s) const {
    auto has = [&](const char* f) { return app.count(f) > 0; };
    auto text = [&](const char* f) { return mValues.at(f); };
    if (has("--sigma-a")) s.medium.sigma_a = parseRgbFlag("--sigma-a", text("--sigma-a"));
    if (has("--sigma-s")) s.medium.sigma_s = parseRgbFlag("--sigma-s", text("--sigma-s"));
    if (has("--density-scale")) s.medium.density_scale = parseNumberFlag("--density-scale", text("--density-scale"));
}

void SceneFlagTable::apply(const CLI::App& app, Scene& s) const {
    auto has = [&](const char* f) { return app.count(f) > 0; };
    auto text = [&](const char* f) { return mValues.at(f); };
    auto num = [&](const char* f) { return parseNumberFlag(f, text(f)); };
    if (has("--grid")) s.grid = text("--grid");
    if (has("--eye")) s.camera.eye = parseVec3Flag("--eye", text("--eye"));
    if (has("--lookat")) s.camera.lookat = parseVec3Flag("--lookat", text("--lookat"));
    if (has("--up")) s.camera.up = parseVec3Flag("--up", text("--up"));
    if (has("--fov")) s.camera.fov = num("--fov");
    if (has("--res")) std::tie(s.camera.width, s.camera.height) = parseResFlag("--res", text("--res"));
    applyMedium(app, s);
    if (has("--g")) s.medium.g = num("--g");
    if (has("--levelset")) s.levelset = parseLevelSetMode(text("--levelset"), "--levelset");
    if (has("--emission-grid")) s.emission_grid = text("--emission-grid");
    if (has("--emission-scale")) s.medium.emission_scale = num("--emission-scale");
    if (has("--emission-color")) s.medium.emission_color = parseRgbFlag("--emission-color", text("--emission-color"));
    if (has("--temperature-grid")) s.temperature_grid = text("--temperature-grid");
    if (has("--temperature-scale")) s.medium.temperature_scale = num("--temperature-scale");
    if (has("--temperature-offset")) s.medium.temperature_offset = num("--temperature-offset");
    if (has("--blackbody-mode")) s.medium.blackbody_mode = parseBlackbodyMode(text("--blackbody-mode"), "--blackbody-mode");
    if (has("--color-grid")) s.color_grid = text("--color-grid");
    if (has("--background")) s.background = parseRgbFlag("--background", text("--background"));
    if (has("--step")) s.render.step = num("--step");
    if (has("--shadow-step")) s.render.shadow_step = num("--shadow-step");
    if (has("--spp")) s.render.spp = int(parseIntegerFlag("--spp", text("--spp"), 1, kMaxSpp));
    if (has("--seed")) s.render.seed = std::uint32_t(parseIntegerFlag("--seed", text("--seed"), 0, 4294967295LL));
    if (has("--traversal")) s.render.traversal = parseTraversal(text("--traversal"), "--traversal");
    if (has("--interpolation")) s.render.interpolation = parseInterpolation(text("--interpolation"), "--interpolation");
    if (has("--shadow-estimator"))
        s.render.shadow_estimator = parseShadowEstimator(text("--shadow-estimator"), "--shadow-estimator");
    if (has("--min-transmittance")) s.render.min_transmittance = num("--min-transmittance");
    if (has("--light-cache")) s.render.light_cache = parseLightCacheMode(text("--light-cache"), "--light-cache");
    if (!mLights.empty() || !mPointLights.empty()) {
        s.lights.clear();
        for (const auto& l : mLights) s.lights.push_back(parseLightFlag("--light", l));
        for (const auto& l : mPointLights) s.lights.push_back(parsePointLightFlag("--point-light", l));
    }
}

}  // namespace vdbmarch::cli
