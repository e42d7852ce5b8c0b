#include "vdbmarch/pipeline/commands/SequenceCommand.h"

#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <unordered_set>
#include <utility>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/DistinctFiles.h"
#include "vdbmarch/pipeline/io/exr/ExrCheck.h"
#include "vdbmarch/pipeline/log/Progress.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"
#include "vdbmarch/pipeline/sequence/FrameList.h"

namespace vdbmarch {
namespace {

/// The request of one frame: its files, and no frame list of its own.
RenderRequest frameRequest(const RenderRequest& base, const SequencePatterns& p, int frame) {
    RenderRequest r = base;
    r.scene.vdb = p.input.at(frame);
    r.scene.frames.clear();
    r.output = p.output.at(frame);
    r.preview = p.preview.at(frame);
    r.deep = p.deep.at(frame);
    return r;
}

/// Every frame's outputs, each a file of its own and none of the inputs: `-o o.####.exr
/// --deep o.###.exr` collide at frame 1000, which a check of one frame would not see.
void requireDistinctFrames(const RenderRequest& base, const SequencePatterns& p, const std::vector<int>& frames) {
    std::vector<NamedFile> outputs = {{"--log-file", base.logFile}}, inputs = {{"--scene", base.sceneFile}};
    for (const int f : frames) {
        outputs.push_back({fmt::format("-o (frame {})", f), p.output.at(f)});
        if (!base.preview.empty()) outputs.push_back({fmt::format("--preview (frame {})", f), p.preview.at(f)});
        if (!base.deep.empty()) outputs.push_back({fmt::format("--deep (frame {})", f), p.deep.at(f)});
        inputs.push_back({fmt::format("the input (frame {})", f), p.input.at(f)});
    }
    requireDistinctFiles(outputs, inputs);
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

/// --framing N: frame N's default camera, or when its grid is empty that of the first
/// later frame on disk with a medium (every task of a farm sequence finds the same one).
std::pair<int, CameraSpec> framingFrame(const SequenceRequest& request, const SequencePatterns& patterns) {
    const int first = request.framing.frame;
    bool empty = false;
    const CameraSpec camera = defaultCameraOf(frameRequest(request.render, patterns, first), &empty);
    if (!empty || !patterns.input.hasField()) return {first, camera};
    for (const int frame : patterns.input.framesOnDisk("input")) {
        if (frame <= first) continue;
        const CameraSpec later = defaultCameraOf(frameRequest(request.render, patterns, frame), &empty);
        if (!empty) return {frame, later};
    }
    return {first, camera};
}

}  // namespace

SequenceResult runSequence(SequenceRequest request, const SequenceLog& log) {
    const auto start = std::chrono::steady_clock::now();
    const SequencePatterns patterns = patternsOf(request);
    const std::vector<int> frames = planFrames(request, log);
    // Mistakes common to every frame (flags, formats, ranges, folders) end the run before
    // its first frame, as they would a still.
    checkRenderRequest(frameRequest(request.render, patterns, frames.front()));
    requireDistinctFrames(request.render, patterns, frames);

    SequenceResult result;
    result.planned = frames.size();
    const bool defaultCamera = !request.render.scene.camera.eye || !request.render.scene.camera.lookat;
    bool framed = false;
    if (defaultCamera && request.framing.kind == Framing::Kind::Frame) {
        const auto [frame, camera] = framingFrame(request, patterns);
        request.render.scene.camera.eye = camera.eye;
        request.render.scene.camera.lookat = camera.lookat;
        framed = true;
        if (log.info)
            log.info(fmt::format("camera framed on frame {}'s medium (--framing {}{}) and kept for the sequence",
                                 frame, request.framing.frame, frame != request.framing.frame ? ", whose grid is empty" : ""));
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
            // An empty frame (the first of a simulation) frames nothing: the next one decides.
            std::optional<CameraSpec> camera;
            if (o.status == FrameOutcome::Status::Rendered && !o.summary.emptyMedium) camera = o.summary.scene.camera;
            if (o.status == FrameOutcome::Status::Skipped && !exrMediumIsEmpty(r.output)) camera = headerCamera(r.output);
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
