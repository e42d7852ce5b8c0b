#include "SceneFlagTable.h"

#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <tuple>
#include <variant>

#include "vdbmarch/pipeline/scene/SceneCheck.h"
#include "vdbmarch/pipeline/scene/SceneFlags.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch::cli {
namespace {

std::string vec(const Vec3& v) { return fmt::format("{:g},{:g},{:g}", v.x, v.y, v.z); }
/// One value when the channels agree, as the flags accept it.
std::string rgb(const Rgb& c) { return c.x == c.y && c.y == c.z ? fmt::format("{:g}", c.x) : vec(c); }

}  // namespace

void SceneFlagTable::add(CLI::App& render) {
    const Scene d;  // the defaults the help states are the scene's own
    addOne(render, "--grid", "grid name, or name[N] for repeated names (default: 'density', else the first "
                             "non-empty fog grid)");
    addOne(render, "--eye", "camera position X,Y,Z (default: frames the medium)");
    addOne(render, "--lookat", "point looked at X,Y,Z (default: centre of the medium)");
    addOne(render, "--up", fmt::format("camera up X,Y,Z (default: {})", vec(d.camera.up)));
    addOne(render, "--fov", fmt::format("horizontal field of view in degrees (default: {:g})", d.camera.fov));
    addOne(render, "--res", fmt::format("image size WxH (default: {}x{})", d.camera.width, d.camera.height));
    addMedium(render);
    addOne(render, "--g", fmt::format("Henyey-Greenstein asymmetry in (-1, 1) (default: {:g})", d.medium.g));
    addOne(render, "--levelset",
           fmt::format("refuse or fog: render a level-set grid as fog, converted with OpenVDB's sdfToFogVolume (0 "
                       "outside, 1 inside, a ramp over the interior half of the band) (default: {})",
                       toString(d.levelset)));
    addOne(render, "--emission-grid", "scalar grid of emission e (model.md §8), picked like --grid; the source is "
                                      "emission-scale * e * colour per world unit (default: none)");
    addOne(render, "--emission-scale", fmt::format("multiplies the emission grid (default: {:g})", d.medium.emission_scale));
    addOne(render, "--emission-color", fmt::format("emission colour R,G,B or one value, without a temperature grid (default: {})",
                                                   rgb(d.medium.emission_color)));
    addOne(render, "--temperature-grid", "scalar grid giving the emission a blackbody colour; needs --emission-grid "
                                         "(default: none)");
    addOne(render, "--temperature-scale", fmt::format("kelvin per unit of the temperature grid (default: {:g})",
                                                      d.medium.temperature_scale));
    addOne(render, "--temperature-offset", fmt::format("subtracted from the temperature grid before scaling (default: {:g})",
                                                       d.medium.temperature_offset));
    addOne(render, "--blackbody-mode", "normalized (luminance 1 at every temperature) or physical (times "
                                       "(K/1000)^4) (default: " + std::string(toString(d.medium.blackbody_mode)) + ")");
    addOne(render, "--color-grid", "colour of the scattering: a vec3 grid (e.g. Cd) or three scalar grids R,G,B "
                                   "(e.g. color_r,color_g,color_b); the rest is absorbed (default: none)");
    addOne(render, "--background", fmt::format("background radiance R,G,B or one value (default: {})", rgb(d.background)));
    addOne(render, "--step", fmt::format("camera-ray step in voxels of the smallest voxel edge (default: {:g})", d.render.step));
    addOne(render, "--shadow-step", fmt::format("shadow-ray step in voxels, lattice estimator only (default: {:g})", d.render.shadow_step));
    addOne(render, "--shadow-estimator",
           "shadow optical depth: exact (per-cell Gauss-Legendre of the interpolant) or lattice (jittered "
           "steps of --shadow-step) (default: " + std::string(toString(d.render.shadow_estimator)) + ")");
    addOne(render, "--spp", fmt::format("samples per pixel, stratified (default: {})", d.render.spp));
    addOne(render, "--seed", fmt::format("jitter seed, an integer in [0, 2^32) (default: {})", d.render.seed));
    addOne(render, "--traversal", fmt::format("auto, hdda or dda (default: {})", toString(d.render.traversal)));
    addOne(render, "--interpolation", fmt::format("trilinear or nearest (default: {})", toString(d.render.interpolation)));
    addOne(render, "--min-transmittance", fmt::format("early termination threshold, 0 disables (default: {:g})", d.render.min_transmittance));
    addOne(render, "--light-cache",
           "option beyond the model: auto, on or off (default: " + std::string(toString(d.render.light_cache)) +
               "): exact shadow depth per light cached on a "
           "sparse lattice, coarse where light varies slowly, instead of a shadow ray per sample; auto uses it "
           "when it traces fewer shadow rays than it saves (see docs/model.md)");
    // One repeatable flag per light type (engine/light/), in LightSpec's order.
    for (std::size_t type = 0; type < kLightTypeCount; ++type)
        std::visit(
            [&](const auto& l) {
                render.add_option(l.kFlag, mLightFlags[type], l.kFlagHelp)
                    ->allow_extra_args(false)
                    ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
            },
            defaultLight(type));
}

void SceneFlagTable::addMedium(CLI::App& app) {
    const Scene d;
    addOne(app, "--sigma-a", fmt::format("absorption R,G,B or one value, 1/world unit per unit density (default: {})",
                                         rgb(d.medium.sigma_a)));
    addOne(app, "--sigma-s", fmt::format("scattering R,G,B or one value, 1/world unit per unit density (default: {})",
                                         rgb(d.medium.sigma_s)));
    addOne(app, "--density-scale", fmt::format("multiplies the density (default: {:g})", d.medium.density_scale));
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
    for (const GridRoleSpec& role : kGridRoles)
        if (has(role.flag)) s.roleGrids[role.role] = text(role.flag);
    if (has("--emission-scale")) s.medium.emission_scale = num("--emission-scale");
    if (has("--emission-color")) s.medium.emission_color = parseRgbFlag("--emission-color", text("--emission-color"));
    if (has("--temperature-scale")) s.medium.temperature_scale = num("--temperature-scale");
    if (has("--temperature-offset")) s.medium.temperature_offset = num("--temperature-offset");
    if (has("--blackbody-mode")) s.medium.blackbody_mode = parseBlackbodyMode(text("--blackbody-mode"), "--blackbody-mode");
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
    if (std::any_of(mLightFlags.begin(), mLightFlags.end(), [](const auto& f) { return !f.empty(); })) {
        s.lights.clear();
        for (std::size_t type = 0; type < kLightTypeCount; ++type)
            for (const auto& l : mLightFlags[type]) s.lights.push_back(parseLightFlag(type, l));
    }
}

}  // namespace vdbmarch::cli
