// vdbmarch: the command line. It only parses arguments and calls the library; every
// error is one line on stderr and a documented exit code (see kExitCodes).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "vdbmarch/pipeline/log/EventLog.h"
#include "vdbmarch/pipeline/log/Progress.h"
#include "vdbmarch/pipeline/commands/SequenceCommand.h"
#include "vdbmarch/pipeline/commands/WindowFlags.h"
#include "vdbmarch/pipeline/io/exr/ExrMerge.h"
#include "vdbmarch/pipeline/commands/RenderCommand.h"
#include "vdbmarch/pipeline/commands/Versions.h"
#include "vdbmarch/pipeline/cluster/SlurmSubmit.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/GuardedFile.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"
#include "vdbmarch/pipeline/scene/SceneFlags.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"
#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"

namespace {

using namespace vdbmarch;

const char* kExitCodes =
    "Exit codes: 0 success, 1 other error, 2 usage error (bad flag, value or scene file),\n"
    "            3 input error (missing, unreadable, corrupt or unsuitable .vdb), 4 output error.";

/// The log of `render` once its flags are read; errors before that are plain text.
std::unique_ptr<EventLog> gLog;
std::FILE* gLogFile = nullptr;
std::string gLogPath;

/// A log file that lost lines (a full disk) fails the run: a farm must not trust it.
int closeLogFile(int code) {
    if (!gLogFile) return code;
    gLog.reset();
    errno = 0;
    const bool lost = std::fflush(gLogFile) != 0 || std::ferror(gLogFile) != 0;
    const int err = errno;
    const bool closeFailed = std::fclose(gLogFile) != 0;
    gLogFile = nullptr;
    if (!lost && !closeFailed) return code;
    std::fprintf(stderr, "vdbmarch: error: --log-file %s: the log could not be written in full: %s\n",
                 shownPath(gLogPath).c_str(), err ? std::strerror(err) : "a write failed");
    return code == 0 ? int(ErrorKind::Output) : code;
}

int fail(const std::string& message, int code) {
    if (gLog) {
        gLog->error(message, code);
        gLog->summary(nullptr, code, 0);
    } else {
        std::fprintf(stderr, "vdbmarch: error: %s\n", singleLine(message, 4000).c_str());
    }
    return code;
}

/// `--log-format json` seen in argv, for errors CLI11 finds before the log exists.
bool asksJsonLog(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--log-format=json" || (a == "--log-format" && i + 1 < argc && std::string(argv[i + 1]) == "json"))
            return true;
    }
    return false;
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

int runSubmit(SubmitRequest request, const std::string& chunk, const std::string& tiles, bool dryRun) {
    request.chunk = int(parseIntegerFlag("--chunk", chunk, 1, 1000000));
    request.tiles = int(parseIntegerFlag("--tiles", tiles, 0, 65536));
    std::error_code ec;
    request.executable = std::filesystem::canonical("/proc/self/exe", ec).string();
    if (request.jobDir.empty()) {
        const std::time_t now = std::time(nullptr);
        char stamp[32];
        std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
        request.jobDir = fmt::format("vdbmarch-jobs/{}-{}-{}", request.jobName, stamp, ::getpid());
    }
    const SubmitPlan plan = writeSubmitPlan(request);
    if (dryRun) {
        std::cout << plan.render.script << "\n";
        if (plan.merge.tasks > 0) std::cout << plan.merge.script << "\n";
        return 0;
    }
    const std::vector<std::string> ids = submitPlan(plan, request);
    std::cout << "render " << ids[0] << "\n";
    if (ids.size() > 1) std::cout << "merge " << ids[1] << "\n";
    std::fprintf(stderr, "vdbmarch: submitted render job %s (%d tasks)%s; scripts and logs in %s\n", ids[0].c_str(),
                 plan.render.tasks,
                 ids.size() > 1 ? fmt::format(" and merge job {} ({} tasks, after {})", ids[1], plan.merge.tasks,
                                              ids[0]).c_str()
                                : "",
                 std::filesystem::absolute(request.jobDir).lexically_normal().c_str());
    return 0;
}

int runInfo(const std::string& path, bool json) {
    const auto grids = inspectFile(path);
    std::cout << (json ? infoJson(path, grids) : infoText(path, grids));
    return 0;
}

}  // namespace

static int runMain(int argc, char** argv) {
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
                     "(percent, elapsed, ETA) every $VDBMARCH_PROGRESS_INTERVAL seconds (default 10; 1 on a terminal), which is shown "
                     "without -v too when stderr is a terminal");
    std::string frames, framing = "first", crop, tile, logFormat = "text", logFile, progressStyle = "auto";
    bool skipExisting = false, failFast = false;
    render->add_option("--frames", frames, "frames of a sequence: 1001-1240, 1001-1240x4 or lists like 1,5,9-12 "
                                           "(default: the scene's \"frames\", else the input's files on disk); the "
                                           "input, -o and --preview take a frame field: ####, %04d, $F or $F4");
    render->add_flag("--skip-existing", skipExisting, "leave frames whose EXR (and preview) are complete alone, so a "
                                                      "killed job resumes");
    render->add_flag("--fail-fast", failFast, "stop at the first failed frame (default: report it and go on)");
    render->add_option("--framing", framing, "default camera of a sequence: first (frame the first rendered frame's "
                                             "medium and keep it), each (reframe every frame) or a frame number (frame "
                                             "that frame's medium, as farm tasks of one sequence do) (default: first)");
    auto* cropOpt = render->add_option("--crop", crop, "render only pixels X0,Y0,X1,Y1 (inclusive-exclusive): the "
                                                      "EXR keeps the full display window and holds the crop as its "
                                                      "data window, pixels equal to the full render's");
    render->add_option("--tile", tile, "render tile I/N (0 <= I < N): rows [floor(I*H/N), floor((I+1)*H/N)); join "
                                       "tiles with 'vdbmarch merge'")
        ->excludes(cropOpt);
    bool listDisplaysFlag = false;
    render->add_option("--ocio", request.display.config, "OCIO config for --preview (default: $OCIO, else the one "
                                                         "installed with vdbmarch)");
    render->add_option("--display", request.display.display, "OCIO display for --preview (default: the config's)");
    render->add_option("--view", request.display.view, "OCIO view for --preview (default: the display's)");
    render->add_flag("--list-displays", listDisplaysFlag, "print the displays and views of the OCIO config and exit");
    render->add_option("--progress", progressStyle, "auto (a line on a terminal or with -v, events in a JSON log), line, alfred "
                                                    "(ALF_PROGRESS n% lines on stdout, for Tractor, OpenCue, "
                                                    "Deadline) or none (default: auto)");
    render->add_option("--log-format", logFormat, "text or json (one JSON object per event per line, schema in "
                                                  "docs/pipeline.md) (default: text)");
    render->add_option("--log-file", logFile, "append the log to PATH instead of stderr");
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

    CLI::App* merge = app.add_subcommand("merge", "join the tiles or crops of one frame into its full EXR");
    merge->footer(footer);
    std::vector<std::string> mergeInputs;
    std::string mergeOutput;
    merge->add_option("tiles", mergeInputs, "the tile EXRs (from --tile or --crop of the same scene)")->required();
    merge->add_option("-o,--output", mergeOutput, "the full frame's EXR")->required();

    CLI::App* submit = app.add_subcommand(
        "submit", "run a render's frames and/or tiles as Slurm job arrays: vdbmarch submit [options] -- render ...");
    submit->footer(footer);
    SubmitRequest submitRequest;
    std::string chunkText = "1", tilesText = "0";
    bool dryRun = false;
    submit->add_option("--frames", submitRequest.frames, "frames (default: the render's --frames; none: a still)");
    submit->add_option("--chunk", chunkText, "frames per task (default: 1)");
    submit->add_option("--tiles", tilesText, "split each frame into N row tiles, joined by a dependent merge job");
    submit->add_option("--job-name", submitRequest.jobName, "Slurm job name prefix (default: vdbmarch)");
    submit->add_option("--job-dir", submitRequest.jobDir, "folder for the scripts, tiles and logs, on storage every "
                                                          "node sees (default: ./vdbmarch-jobs/NAME-TIME)");
    submit->add_option("--sbatch-arg", submitRequest.sbatchArgs, "an sbatch option for both jobs, repeatable, e.g. "
                                                                 "--sbatch-arg=--partition=farm")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    submit->add_flag("--dry-run", dryRun, "write the scripts and print their paths; submit nothing");
    submit->add_option("command", submitRequest.renderArgs, "the render command after --")->required();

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
        const char* help = render->parsed() ? "vdbmarch render --help"
                           : info->parsed() ? "vdbmarch info --help"
                           : merge->parsed() ? "vdbmarch merge --help"
                           : submit->parsed() ? "vdbmarch submit --help"
                                             : "vdbmarch --help";
        if (asksJsonLog(argc, argv))
            gLog = std::make_unique<EventLog>(LogFormat::Json, stderr, stdout, ProgressStyle::None, false, false);
        return fail(fmt::format("{} (see {})", singleLine(e.what(), 300), help), 2);
    }

    try {
        if (info->parsed()) return runInfo(infoInput, json);

        installSignalCleanup();
        if (merge->parsed()) {
            mergeTiles(mergeInputs, mergeOutput);
            return 0;
        }
        if (submit->parsed()) return runSubmit(submitRequest, chunkText, tilesText, dryRun);
        if (listDisplaysFlag) {
            std::cout << listDisplays(request.display);
            return 0;
        }
        const bool terminal = ::isatty(STDERR_FILENO) != 0;
        const LogFormat format = parseLogFormat(logFormat, "--log-format");
        // Until the log is open, a JSON log's errors are JSON lines on stderr.
        if (format == LogFormat::Json)
            gLog = std::make_unique<EventLog>(format, stderr, stdout, ProgressStyle::None, false, false);
        const ProgressStyle style = parseProgressStyle(progressStyle, "--progress");
        if (!logFile.empty()) {
            std::string problem;
            gLogFile = openForAppend(logFile, problem);
            if (!gLogFile) {
                // Plain text even in JSON mode: the log that would hold the JSON is the problem.
                gLog.reset();
                throw outputError("--log-file: " + guardMessage("log file", logFile, problem, "write"));
            }
            gLogPath = logFile;
        }
        gLog = std::make_unique<EventLog>(format, gLogFile ? gLogFile : stderr, stdout, style,
                                          gLogFile ? false : terminal, verbose);

        SequenceRequest seq;
        if (!scenePath.empty()) request.scene = loadSceneFile(scenePath);
        flags.apply(*render, request.scene);
        if (!input.empty()) request.scene.vdb = input;
        request.preview = preview;
        request.exr.compression = compression;
        request.options.threads = int(parseIntegerFlag("--threads", threadsText, 0, 4096));
        if (!crop.empty()) request.options.window = parseCrop(crop, "--crop");
        if (!tile.empty()) request.options.window = parseTile(tile, "--tile");
        // Read for every render, so a bad value fails alike on a terminal and in a batch job.
        double progressInterval = progressIntervalSeconds();
        // A person watching a terminal wants the line to move; a log wants few lines.
        const char* intervalEnv = std::getenv(kProgressIntervalEnv);
        if (terminal && !gLogFile && format == LogFormat::Text && !(intervalEnv && *intervalEnv))
            progressInterval = kTerminalProgressInterval;
        if (gLog->showsProgress()) {
            // Alfred's percent is wanted often; the interval still bounds it.
            request.options.progressInterval =
                style == ProgressStyle::Alfred ? std::min(progressInterval, 1.0) : progressInterval;
            request.options.progress = [](const RenderProgress& p) { gLog->progress(p); };
        }
        seq.render = std::move(request);
        seq.frames = frames;
        seq.skipExisting = skipExisting;
        seq.failFast = failFast;
        seq.framing = parseFraming(framing, "--framing");
        const SequenceLog log = gLog->sequenceLog();
        if (!isSequence(seq)) {
            gLog->start("render");
            if (seq.skipExisting) checkRenderRequest(seq.render);  // bad flags fail even when nothing is left to do
            if (seq.skipExisting && outputsComplete(seq.render)) {
                gLog->info(fmt::format("{} is complete; skipped (--skip-existing)", seq.render.output));
                gLog->summary(nullptr, 0, 0);
                return 0;
            }
            const RenderSummary done = runRender(std::move(seq.render), log.render);
            gLog->summary(nullptr, 0, done.seconds);
            return 0;
        }
        gLog->start("render");
        const SequenceResult result = runSequence(std::move(seq), log);
        gLog->summary(&result, result.exitCode(), result.seconds);
        return result.exitCode();
    } catch (const Error& e) {
        return fail(e.what(), e.exitCode());
    } catch (const std::bad_alloc&) {
        return fail("out of memory (std::bad_alloc); lower --res, --spp or the volume's size", 1);
    } catch (const std::exception& e) {
        return fail(e.what(), 1);
    }
}

int main(int argc, char** argv) { return closeLogFile(runMain(argc, argv)); }
