// vdbmarch render: a still, a window of one, or a sequence of frames, to EXR and preview.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>

#include "CliLog.h"
#include "SceneFlagTable.h"
#include "Subcommand.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/film/DeepPixel.h"
#include "vdbmarch/pipeline/commands/LayerFlags.h"
#include "vdbmarch/pipeline/commands/SequenceCommand.h"
#include "vdbmarch/pipeline/commands/WindowFlags.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"
#include "vdbmarch/pipeline/log/Progress.h"
#include "vdbmarch/pipeline/modules/VolumeModule.h"
#include "vdbmarch/pipeline/scene/SceneFlags.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch::cli {

namespace {

class RenderSubcommand : public Subcommand {
public:
    void add(CLI::App& app, const std::function<std::string()>& footer) override;
    int run() override;

private:
    void addOutputFlags();
    void addSequenceFlags();
    void addDisplayAndLogFlags();
    /// The log the flags ask for, in place of the plain-text one; returns its progress style.
    ProgressStyle openLog(bool terminal, LogFormat format);
    /// The request from the scene file, the flags and the input, in that order.
    SequenceRequest request(bool terminal, LogFormat format, ProgressStyle style);

    RenderRequest mRequest;
    std::optional<Scene> mSceneFile;  ///< --scene, when openLog() has read it already
    SceneFlagTable mScene;
    std::string mInput, mScenePath, mPreview, mCompression = "zip", mThreads = "0";
    std::string mFrames, mFraming = "first", mCrop, mTile, mLogFormat = "text", mLogFile, mProgress = "auto";
    std::string mExposure, mLayers, mDeepOpacity;
    bool mVerbose = false, mSkipExisting = false, mFailFast = false, mListDisplays = false;
};

void RenderSubcommand::add(CLI::App& app, const std::function<std::string()>& footer) {
    mApp = app.add_subcommand("render", "render a .vdb to a linear EXR (and an optional preview)");
    mApp->footer(footer);
    addOutputFlags();
    addSequenceFlags();
    addDisplayAndLogFlags();
    mScene.add(*mApp);
}

void RenderSubcommand::addOutputFlags() {
    mApp->add_option("input", mInput, "the .vdb file (overrides the scene's \"vdb\")");
    mApp->add_option("-o,--output", mRequest.output, "output EXR path (required)");
    mApp->add_option("--scene", mScenePath, "scene file (JSON, see docs/scene.md); flags override it");
    mApp->add_option("--preview", mPreview, "also write a display-referred 8-bit image (PNG/JPEG/TIFF) via OCIO");
    mApp->add_flag("--half", mRequest.exr.half, "write 16-bit half channels (default: 32-bit float)");
    mApp->add_option("--compression", mCompression, "EXR compression: none, rle, zips, zip, piz, pxr24, b44, b44a, "
                                                    "dwaa, dwab (default: zip)");
    mApp->add_option("--layers", mLayers,
                     fmt::format("also write output layers into the EXR (model.md §9, docs/compositing.md): a "
                                 "comma-separated list of {}, or all; they add up to the beauty, which never changes",
                                 layerNamesText("light0..lightN")));
    mApp->add_option("--deep", mRequest.deep, "also write a deep scanline EXR (model.md §9): each pixel's ray split "
                                              "into samples Z, ZBack, A and premultiplied RGB that flatten to the beauty; "
                                              "written with the EXR, both or neither");
    mApp->add_option("--deep-opacity", mDeepOpacity,
                     fmt::format("the most opacity one deep sample may gather, in (0, 1]: smaller means more samples "
                                 "and finer holdouts (default: {:g})",
                                 kDefaultDeepOpacity));
    mApp->add_option("--threads", mThreads, "worker threads, 0 = all cores, more are capped to the cores (default: 0); "
                                            "pixels do not depend on it");
    mApp->add_flag("-v,--verbose", mVerbose,
                   "log load time, memory, traversal choice, rays/s and samples/s, and progress of a long render "
                   "(percent, elapsed, ETA) every $VDBMARCH_PROGRESS_INTERVAL seconds (default 10; 1 on a terminal), "
                   "which is shown without -v too when stderr is a terminal");
}

void RenderSubcommand::addSequenceFlags() {
    mApp->add_option("--frames", mFrames, "frames of a sequence: 1001-1240, 1001-1240x4 or lists like 1,5,9-12 "
                                          "(default: the scene's \"frames\", else the input's files on disk); the "
                                          "input, -o, --preview and --deep take a frame field: ####, %04d, $F or $F4");
    mApp->add_flag("--skip-existing", mSkipExisting, "leave frames whose EXR (and preview) are complete alone, so a "
                                                     "killed job resumes");
    mApp->add_flag("--fail-fast", mFailFast, "stop at the first failed frame (default: report it and go on)");
    mApp->add_option("--framing", mFraming, "default camera of a sequence: first (frame the first rendered frame's "
                                            "medium and keep it), each (reframe every frame) or a frame number (frame "
                                            "that frame's medium, as farm tasks of one sequence do) (default: first)");
    auto* crop = mApp->add_option("--crop", mCrop, "render only pixels X0,Y0,X1,Y1 (inclusive-exclusive): the "
                                                   "EXR keeps the full display window and holds the crop as its "
                                                   "data window, pixels equal to the full render's");
    mApp->add_option("--tile", mTile, "render tile I/N (0 <= I < N): rows [floor(I*H/N), floor((I+1)*H/N)); join "
                                      "tiles with 'vdbmarch merge'")
        ->excludes(crop);
}

void RenderSubcommand::addDisplayAndLogFlags() {
    mApp->add_option("--ocio", mRequest.display.config, "OCIO config for --preview (default: $OCIO, else the one "
                                                        "installed with vdbmarch)");
    mApp->add_option("--display", mRequest.display.display, "OCIO display for --preview (default: the config's)");
    mApp->add_option("--view", mRequest.display.view, "OCIO view for --preview (default: the display's); the "
                                                      "bundled config has Standard, ACES 1.0 SDR-video (filmic: "
                                                      "highlights roll off, for fire) and Raw");
    mApp->add_option("--exposure", mExposure, "stops of exposure for --preview: its linear values times 2^STOPS "
                                              "before the view, in [-64, 64] (default: 0; the EXR is never scaled)");
    mApp->add_flag("--list-displays", mListDisplays, "print the displays and views of the OCIO config and exit");
    mApp->add_option("--progress", mProgress, "auto (a line on a terminal or with -v, events in a JSON log), line, "
                                              "alfred (ALF_PROGRESS n% lines on stdout, for Tractor, OpenCue, "
                                              "Deadline) or none (default: auto)");
    mApp->add_option("--log-format", mLogFormat, "text or json (one JSON object per event per line, schema in "
                                                 "docs/pipeline.md) (default: text)");
    mApp->add_option("--log-file", mLogFile, "append the log to PATH instead of stderr");
}

ProgressStyle RenderSubcommand::openLog(bool terminal, LogFormat format) {
    CliLog& cli = CliLog::instance();
    // Until the log is open, a JSON log's errors are JSON lines on stderr.
    if (format == LogFormat::Json) cli.useJsonOnStderr();
    const ProgressStyle style = parseProgressStyle(mProgress, "--progress");
    // Before it is opened: a log appended to an image or an input would ruin it. The input
    // may come from the scene file, read here for its "vdb" alone (a scene that does not
    // parse is refused again once the log is open, into the log).
    std::string input = mInput;
    if (input.empty() && !mScenePath.empty() && !mLogFile.empty()) {
        try {
            mSceneFile = loadSceneFile(mScenePath);
            input = mSceneFile->vdb;
        } catch (const Error&) {
        }
    }
    const char* ocioEnv = std::getenv("OCIO");
    requireLogApart(mLogFile, {{"-o", mRequest.output}, {"--preview", mPreview}, {"--deep", mRequest.deep}},
                    {{"the input", input},
                     {"--scene", mScenePath},
                     {"--ocio", mRequest.display.config},
                     {"$OCIO", ocioEnv ? ocioEnv : ""}});
    std::FILE* file = mLogFile.empty() ? nullptr : cli.openFile(mLogFile);
    cli.use(std::make_unique<EventLog>(format, file ? file : stderr, stdout, style, file ? false : terminal, mVerbose));
    return style;
}

SequenceRequest RenderSubcommand::request(bool terminal, LogFormat format, ProgressStyle style) {
    EventLog& log = *CliLog::instance().log();
    SequenceRequest seq;
    if (!mScenePath.empty()) mRequest.scene = mSceneFile ? std::move(*mSceneFile) : loadSceneFile(mScenePath);
    mScene.apply(*mApp, mRequest.scene);
    if (!mInput.empty()) mRequest.scene.vdb = mInput;
    mRequest.preview = mPreview;
    mRequest.logFile = mLogFile;
    mRequest.sceneFile = mScenePath;
    if (!mExposure.empty()) {
        const double stops = parseNumberFlag("--exposure", mExposure);
        if (!(std::abs(stops) <= 64)) throw usageError(fmt::format("--exposure {}: expected stops in [-64, 64]", mExposure));
        mRequest.display.exposure = stops;
    }
    mRequest.exr.compression = mCompression;
    if (!mLayers.empty()) mRequest.options.layers = parseLayers(mLayers, mRequest.scene.lights.size());
    if (mApp->count("--deep") > 0 && mRequest.deep.empty()) throw usageError("--deep: expected FILE.exr, got an empty path");
    if (!mDeepOpacity.empty()) {
        mRequest.deepOpacity = parseNumberFlag("--deep-opacity", mDeepOpacity);
        if (!(mRequest.deepOpacity > 0 && mRequest.deepOpacity <= 1))
            throw usageError(fmt::format("--deep-opacity {}: expected a value in (0, 1]", mDeepOpacity));
        if (mRequest.deep.empty()) throw usageError("--deep-opacity needs --deep FILE.exr");
    }
    mRequest.options.threads = int(parseIntegerFlag("--threads", mThreads, 0, 4096));
    if (!mCrop.empty()) mRequest.options.window = parseCrop(mCrop, "--crop");
    if (!mTile.empty()) mRequest.options.window = parseTile(mTile, "--tile");
    // Read for every render, so a bad value fails alike on a terminal and in a batch job.
    double interval = progressIntervalSeconds();
    // A person watching a terminal wants the line to move; a log wants few lines.
    const char* intervalEnv = std::getenv(kProgressIntervalEnv);
    if (terminal && !CliLog::instance().hasFile() && format == LogFormat::Text && !(intervalEnv && *intervalEnv))
        interval = kTerminalProgressInterval;
    if (log.showsProgress()) {
        // Alfred's percent is wanted often; the interval still bounds it.
        mRequest.options.progressInterval = style == ProgressStyle::Alfred ? std::min(interval, 1.0) : interval;
        mRequest.options.progress = [&log](const RenderProgress& p) { log.progress(p); };
    }
    seq.render = std::move(mRequest);
    seq.frames = mFrames;
    seq.skipExisting = mSkipExisting;
    seq.failFast = mFailFast;
    seq.framing = parseFraming(mFraming, "--framing");
    return seq;
}

int RenderSubcommand::run() {
    installSignalCleanup();
    if (mListDisplays) {
        std::cout << listDisplays(mRequest.display);
        return 0;
    }
    const bool terminal = ::isatty(STDERR_FILENO) != 0;
    const LogFormat format = parseLogFormat(mLogFormat, "--log-format");
    const ProgressStyle style = openLog(terminal, format);
    SequenceRequest seq = request(terminal, format, style);
    return volumeModule().render(std::move(seq), *CliLog::instance().log());
}

}  // namespace

std::unique_ptr<Subcommand> makeRenderSubcommand() { return std::make_unique<RenderSubcommand>(); }

}  // namespace vdbmarch::cli
