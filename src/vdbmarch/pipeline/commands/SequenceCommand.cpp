#include "vdbmarch/pipeline/commands/SequenceCommand.h"

#include "vdbmarch/pipeline/io/GuardedFile.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <unordered_set>

#include "vdbmarch/pipeline/log/Progress.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/exr/ExrCheck.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"
#include "vdbmarch/pipeline/sequence/FrameList.h"
#include "vdbmarch/pipeline/sequence/FramePattern.h"

namespace vdbmarch {
namespace {

struct Patterns {
    FramePattern input, output, preview;
};

Patterns patternsOf(const SequenceRequest& r) {
    return {FramePattern::parse(r.render.scene.vdb, "input"), FramePattern::parse(r.render.output, "-o"),
            FramePattern::parse(r.render.preview, "--preview")};
}

/// The request of one frame: its files, and no frame list of its own.
RenderRequest frameRequest(const RenderRequest& base, const Patterns& p, int frame) {
    RenderRequest r = base;
    r.scene.vdb = p.input.at(frame);
    r.scene.frames.clear();
    r.output = p.output.at(frame);
    r.preview = p.preview.at(frame);
    return r;
}

/// The resolved camera in a finished frame's header, if it has one with eye and lookat.
std::optional<CameraSpec> headerCamera(const std::string& exr) {
    const std::string json = exrSceneJson(exr);
    if (json.empty()) return std::nullopt;
    try {
        const Scene s = sceneFromJson(json, "", exr);
        if (s.camera.eye && s.camera.lookat) return s.camera;
    } catch (const Error&) {
    }
    return std::nullopt;
}

}  // namespace

bool outputsComplete(const RenderRequest& r) {
    const PixelWindow w = r.options.window.resolve(r.scene.camera.width, r.scene.camera.height);
    return isCompleteExr(r.output, {w.x0, w.y0, w.width(), w.height(), r.scene.camera.width, r.scene.camera.height}) &&
           (r.preview.empty() || GuardedInput(r.preview).ok());
}

Framing parseFraming(const std::string& text, const std::string& what) {
    if (text == "first") return {};
    if (text == "each") return {Framing::Kind::Each, 0};
    if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos && text.size() <= 9)
        return {Framing::Kind::Frame, std::stoi(text)};
    throw usageError(fmt::format("{} '{}': expected first, each or a frame number", what, text));
}

bool isSequence(const SequenceRequest& request) {
    if (!request.frames.empty() || !request.render.scene.frames.empty()) return true;
    const Patterns p = patternsOf(request);
    // A file that exists under the very name is a still, whatever characters it holds.
    std::error_code ec;
    const bool literalInput = std::filesystem::is_regular_file(request.render.scene.vdb, ec);
    return (p.input.hasField() && !literalInput) || p.output.hasField();
}

std::vector<int> planFrames(const SequenceRequest& request, const SequenceLog& log) {
    const Patterns p = patternsOf(request);
    std::vector<int> frames;
    if (!request.frames.empty()) {
        frames = parseFrameList(request.frames, "--frames");
    } else if (!request.render.scene.frames.empty()) {
        frames = parseFrameList(request.render.scene.frames, "scene field 'frames'");
    } else {
        if (!p.input.hasField())
            throw usageError(fmt::format("-o {} holds a frame field but the input '{}' does not; give --frames",
                                         request.render.output, request.render.scene.vdb));
        frames = p.input.framesOnDisk("input");
        if (frames.empty())
            throw inputError(fmt::format("no frames: no file matches '{}' (give --frames to name them)",
                                         request.render.scene.vdb));
        const std::string gaps = describeGaps(frames);
        if (!gaps.empty() && log.render.warning)
            log.render.warning(fmt::format("'{}': frames {} found, {} missing", request.render.scene.vdb,
                                           describeFrames(frames), gaps));
    }
    if (frames.size() > 1) {
        if (!p.output.hasField())
            throw usageError(fmt::format("-o {}: {} frames need a frame field in the output, e.g. out.####.exr",
                                         request.render.output, frames.size()));
        if (!request.render.preview.empty() && !p.preview.hasField())
            throw usageError(fmt::format("--preview {}: {} frames need a frame field in the preview too",
                                         request.render.preview, frames.size()));
    }
    return frames;
}

int SequenceResult::exitCode() const {
    for (const FrameOutcome& f : frames)
        if (f.status == FrameOutcome::Status::Failed) return f.exitCode;
    return frames.size() == planned ? 0 : int(ErrorKind::Other);
}

std::string SequenceResult::summary() const {
    std::size_t rendered = 0, skipped = 0;
    std::vector<int> failed;
    for (const FrameOutcome& f : frames) {
        if (f.status == FrameOutcome::Status::Rendered) ++rendered;
        if (f.status == FrameOutcome::Status::Skipped) ++skipped;
        if (f.status == FrameOutcome::Status::Failed) failed.push_back(f.frame);
    }
    std::string s = fmt::format("{} frame{}: {} rendered", planned, planned == 1 ? "" : "s", rendered);
    if (skipped > 0) s += fmt::format(", {} skipped (complete)", skipped);
    if (!failed.empty()) s += fmt::format(", {} failed ({})", failed.size(), describeFrames(failed));
    if (frames.size() < planned) s += fmt::format(", {} not attempted (--fail-fast)", planned - frames.size());
    return s + fmt::format(" in {}", describeDuration(seconds));
}

SequenceResult runSequence(SequenceRequest request, const SequenceLog& log) {
    const auto start = std::chrono::steady_clock::now();
    const Patterns patterns = patternsOf(request);
    const std::vector<int> frames = planFrames(request, log);
    // Mistakes common to every frame (flags, formats, ranges, folders) end the run before
    // its first frame, as they would a still.
    checkRenderRequest(frameRequest(request.render, patterns, frames.front()));

    SequenceResult result;
    result.planned = frames.size();
    const bool defaultCamera = !request.render.scene.camera.eye || !request.render.scene.camera.lookat;
    bool framed = false;
    if (defaultCamera && request.framing.kind == Framing::Kind::Frame) {
        const CameraSpec camera = defaultCameraOf(frameRequest(request.render, patterns, request.framing.frame));
        request.render.scene.camera.eye = camera.eye;
        request.render.scene.camera.lookat = camera.lookat;
        framed = true;
        if (log.info)
            log.info(fmt::format("camera framed on frame {}'s medium (--framing {}) and kept for the sequence",
                                 request.framing.frame, request.framing.frame));
    }
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const RenderRequest r = frameRequest(request.render, patterns, frames[i]);
        FrameOutcome o;
        o.frame = frames[i];
        o.input = r.scene.vdb;
        o.output = r.output;
        if (log.frameStart) log.frameStart(i, frames.size(), o);
        if (request.skipExisting && outputsComplete(r)) {
            o.status = FrameOutcome::Status::Skipped;
        } else {
            try {
                o.summary = runRender(r, log.render);
            } catch (const Error& e) {
                o.status = FrameOutcome::Status::Failed;
                o.exitCode = e.exitCode();
                o.error = e.what();
            } catch (const std::bad_alloc&) {
                o.status = FrameOutcome::Status::Failed;
                o.exitCode = int(ErrorKind::Other);
                o.error = "out of memory (std::bad_alloc)";
            } catch (const std::exception& e) {
                o.status = FrameOutcome::Status::Failed;
                o.exitCode = int(ErrorKind::Other);
                o.error = e.what();
            }
        }
        if (defaultCamera && !framed && request.framing.kind == Framing::Kind::First) {
            // The medium moves and grows over a sequence; a camera reframed each frame would
            // jump. A resumed run takes the camera from the first finished frame's header,
            // so it frames as the interrupted run did.
            std::optional<CameraSpec> camera;
            if (o.status == FrameOutcome::Status::Rendered) camera = o.summary.scene.camera;
            if (o.status == FrameOutcome::Status::Skipped) camera = headerCamera(r.output);
            if (camera) {
                request.render.scene.camera.eye = camera->eye;
                request.render.scene.camera.lookat = camera->lookat;
                framed = true;
                if (log.info)
                    log.info(fmt::format("camera framed on frame {}'s medium{} and kept for the sequence "
                                         "(--framing each reframes every frame)",
                                         o.frame, o.status == FrameOutcome::Status::Skipped ? " (from its EXR)" : ""));
            }
        }
        result.frames.push_back(o);
        if (log.frameEnd) log.frameEnd(i, frames.size(), result.frames.back());
        if (o.status == FrameOutcome::Status::Failed && request.failFast) break;
    }
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

}  // namespace vdbmarch
