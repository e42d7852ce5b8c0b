// vdbmarch: the command line. It only parses arguments and calls the library; every
// error is one line on stderr and a documented exit code (see kExitCodes).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <map>
#include <optional>

#include "vdbmarch/app/Progress.h"
#include "vdbmarch/app/RenderCommand.h"
#include "vdbmarch/app/Versions.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/output/PendingFile.h"
#include "vdbmarch/output/Preview.h"
#include "vdbmarch/scene/SceneFlags.h"
#include "vdbmarch/scene/SceneJson.h"
#include "vdbmarch/volume/FileInfo.h"

namespace {

using namespace vdbmarch;

const char* kExitCodes =
    "Exit codes: 0 success, 1 other error, 2 usage error (bad flag, value or scene file),\n"
    "            3 input error (missing, unreadable, corrupt or unsuitable .vdb), 4 output error.";

/// The progress line(s) of `render`, when shown (stderr is a terminal, or -v).
std::optional<ProgressText> gProgress;

/// Ends an open progress line on a terminal before other text goes to stderr.
void closeProgressLine() {
    if (!gProgress) return;
    const std::string t = gProgress->close();
    std::fputs(t.c_str(), stderr);
}

int fail(const std::string& message, int code) {
    closeProgressLine();
    std::fprintf(stderr, "vdbmarch: error: %s\n", singleLine(message, 4000).c_str());
    return code;
}

/// Scene flags are taken as text and parsed by the library, so their errors are ours.
struct SceneFlags {
    std::map<std::string, std::string> values;  // flag -> text, for the flags given
    std::vector<std::string> lights;

    void add(CLI::App& app, const std::string& flag, const std::string& help) {
        app.add_option(flag, values[flag], help);
    }
    bool has(const CLI::App& app, const std::string& flag) const { return app.count(flag) > 0; }

    void apply(const CLI::App& app, Scene& s) const {
        auto text = [&](const char* f) { return values.at(f); };
        auto num = [&](const char* f) { return parseNumberFlag(f, text(f)); };
        if (has(app, "--grid")) s.grid = text("--grid");
        if (has(app, "--eye")) s.camera.eye = parseVec3Flag("--eye", text("--eye"));
        if (has(app, "--lookat")) s.camera.lookat = parseVec3Flag("--lookat", text("--lookat"));
        if (has(app, "--up")) s.camera.up = parseVec3Flag("--up", text("--up"));
        if (has(app, "--fov")) s.camera.fov = num("--fov");
        if (has(app, "--res")) std::tie(s.camera.width, s.camera.height) = parseResFlag("--res", text("--res"));
        if (has(app, "--sigma-a")) s.medium.sigma_a = parseRgbFlag("--sigma-a", text("--sigma-a"));
        if (has(app, "--sigma-s")) s.medium.sigma_s = parseRgbFlag("--sigma-s", text("--sigma-s"));
        if (has(app, "--g")) s.medium.g = num("--g");
        if (has(app, "--density-scale")) s.medium.density_scale = num("--density-scale");
        if (has(app, "--background")) s.background = parseRgbFlag("--background", text("--background"));
        if (has(app, "--step")) s.render.step = num("--step");
        if (has(app, "--shadow-step")) s.render.shadow_step = num("--shadow-step");
        if (has(app, "--spp")) s.render.spp = int(parseIntegerFlag("--spp", text("--spp"), 1, kMaxSpp));
        if (has(app, "--seed"))
            s.render.seed = std::uint32_t(parseIntegerFlag("--seed", text("--seed"), 0, 4294967295LL));
        if (has(app, "--traversal")) s.render.traversal = parseTraversal(text("--traversal"), "--traversal");
        if (has(app, "--interpolation"))
            s.render.interpolation = parseInterpolation(text("--interpolation"), "--interpolation");
        if (has(app, "--shadow-estimator"))
            s.render.shadow_estimator = parseShadowEstimator(text("--shadow-estimator"), "--shadow-estimator");
        if (has(app, "--min-transmittance")) s.render.min_transmittance = num("--min-transmittance");
        if (has(app, "--light-cache"))
            s.render.light_cache = parseLightCacheMode(text("--light-cache"), "--light-cache");
        if (!lights.empty()) {
            s.lights.clear();
            for (const auto& l : lights) s.lights.push_back(parseLightFlag("--light", l));
        }
    }
};

int runInfo(const std::string& path, bool json) {
    const auto grids = inspectFile(path);
    std::cout << (json ? infoJson(path, grids) : infoText(path, grids));
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"vdbmarch: physically based single-scattering renderer for OpenVDB fog volumes"};
    app.require_subcommand(1);
    app.set_version_flag("--version", versionLine());
    // Computed only when help is shown: loading the OCIO config costs every run otherwise.
    const auto footer = [] { return std::string(kExitCodes) + "\n" + versionLine() + "\nColour: " + describeDisplayConfig(); };
    app.footer(footer);

    CLI::App* render = app.add_subcommand("render", "render a .vdb to a linear EXR (and an optional preview)");
    render->footer(footer);
    std::string input, scenePath, preview, compression = "zip", threadsText = "0";
    RenderRequest request;
    bool verbose = false;
    render->add_option("input", input, "the .vdb file (overrides the scene's \"vdb\")");
    render->add_option("-o,--output", request.output, "output EXR path (required)");
    render->add_option("--scene", scenePath, "scene file (JSON, see docs/scene.md); flags override it");
    render->add_option("--preview", preview, "also write a display-referred 8-bit image (PNG/JPEG/TIFF) via OCIO");
    render->add_flag("--half", request.exr.half, "write 16-bit half channels (default: 32-bit float)");
    render->add_option("--compression", compression, "EXR compression: none, rle, zips, zip, piz, pxr24, b44, b44a, "
                                                     "dwaa, dwab (default: zip)");
    render->add_option("--threads", threadsText, "worker threads, 0 = all cores, more are capped to the cores (default: 0); pixels do not depend on it");
    render->add_flag("-v,--verbose", verbose,
                     "log load time, memory, traversal choice, rays/s and samples/s, and progress of a long render "
                     "(percent, elapsed, ETA) every $VDBMARCH_PROGRESS_INTERVAL seconds (default 10), which is shown "
                     "without -v too when stderr is a terminal");
    SceneFlags flags;
    flags.add(*render, "--grid", "grid name, or name[N] for repeated names (default: 'density', else the first "
                                 "non-empty fog grid)");
    flags.add(*render, "--eye", "camera position X,Y,Z (default: frames the medium)");
    flags.add(*render, "--lookat", "point looked at X,Y,Z (default: centre of the medium)");
    flags.add(*render, "--up", "camera up X,Y,Z (default: 0,1,0)");
    flags.add(*render, "--fov", "horizontal field of view in degrees (default: 40)");
    flags.add(*render, "--res", "image size WxH (default: 640x360)");
    flags.add(*render, "--sigma-a", "absorption R,G,B or one value, 1/world unit per unit density (default: 0)");
    flags.add(*render, "--sigma-s", "scattering R,G,B or one value, 1/world unit per unit density (default: 1)");
    flags.add(*render, "--g", "Henyey-Greenstein asymmetry in (-1, 1) (default: 0)");
    flags.add(*render, "--density-scale", "multiplies the density (default: 1)");
    flags.add(*render, "--background", "background radiance R,G,B or one value (default: 0)");
    flags.add(*render, "--step", "camera-ray step in voxels of the smallest voxel edge (default: 0.5)");
    flags.add(*render, "--shadow-step", "shadow-ray step in voxels, lattice estimator only (default: 1)");
    flags.add(*render, "--shadow-estimator",
              "shadow optical depth: exact (per-cell Gauss-Legendre of the interpolant) or lattice (jittered "
              "steps of --shadow-step) (default: exact)");
    flags.add(*render, "--spp", "samples per pixel, stratified (default: 1)");
    flags.add(*render, "--seed", "jitter seed, an integer in [0, 2^32) (default: 0)");
    flags.add(*render, "--traversal", "auto, hdda or dda (default: auto)");
    flags.add(*render, "--interpolation", "trilinear or nearest (default: trilinear)");
    flags.add(*render, "--min-transmittance", "early termination threshold, 0 disables (default: 1e-4)");
    flags.add(*render, "--light-cache",
              "option beyond the model: auto, on or off (default: auto): exact shadow depth per light cached on a "
              "sparse lattice, coarse where light varies slowly, instead of a shadow ray per sample; auto uses it "
              "when it traces fewer shadow rays than it saves (see docs/model.md)");
    render->add_option("--light", flags.lights,
                       "directional light X,Y,Z,R,G,B or X,Y,Z,E (toward the light); repeatable, replaces the "
                       "default light normalize(0.3,0.8,0.52) with irradiance 3")
        ->allow_extra_args(false)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);

    CLI::App* info = app.add_subcommand("info", "list the grids of a .vdb file");
    info->footer(footer);
    std::string infoInput;
    bool json = false;
    info->add_option("input", infoInput, "the .vdb file")->required();
    info->add_flag("--json", json, "machine-readable JSON");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // CLI11's own wording, in our one-line format, pointing to the help that applies.
        const char* help = render->parsed() ? "vdbmarch render --help" : info->parsed() ? "vdbmarch info --help"
                                                                                      : "vdbmarch --help";
        return fail(fmt::format("{} (see {})", singleLine(e.what(), 300), help), 2);
    }

    try {
        if (info->parsed()) return runInfo(infoInput, json);

        installSignalCleanup();
        if (!scenePath.empty()) request.scene = loadSceneFile(scenePath);
        flags.apply(*render, request.scene);
        if (!input.empty()) request.scene.vdb = input;
        request.preview = preview;
        request.exr.compression = compression;
        request.options.threads = int(parseIntegerFlag("--threads", threadsText, 0, 4096));
        // Read for every render, so a bad value fails alike on a terminal and in a batch job.
        const double progressInterval = progressIntervalSeconds();
        if (verbose || ::isatty(STDERR_FILENO)) {
            gProgress.emplace(::isatty(STDERR_FILENO) != 0);
            request.options.progressInterval = progressInterval;
            request.options.progress = [](const RenderProgress& p) {
                const std::string t = gProgress->update(p);
                std::fputs(t.c_str(), stderr);
                std::fflush(stderr);
            };
        }
        RenderLog log;
        log.warning = [](const std::string& m) {
            closeProgressLine();
            std::fprintf(stderr, "vdbmarch: warning: %s\n", singleLine(m).c_str());
        };
        if (verbose)
            log.verbose = [](const std::string& m) {
                closeProgressLine();
                std::fprintf(stderr, "vdbmarch: %s\n", m.c_str());
            };
        runRender(std::move(request), log);
        return 0;
    } catch (const Error& e) {
        return fail(e.what(), e.exitCode());
    } catch (const std::bad_alloc&) {
        return fail("out of memory (std::bad_alloc); lower --res, --spp or the volume's size", 1);
    } catch (const std::exception& e) {
        return fail(e.what(), 1);
    }
}
