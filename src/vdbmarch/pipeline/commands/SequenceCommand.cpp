#include "vdbmarch/pipeline/commands/SequenceCommand.h"

#include "vdbmarch/pipeline/io/DistinctFiles.h"
#include "vdbmarch/pipeline/io/GuardedFile.h"

#include <fmt/format.h>

#include <filesystem>
#include <optional>

#include "vdbmarch/pipeline/log/Progress.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/exr/ExrCheck.h"
#include "vdbmarch/pipeline/sequence/FrameList.h"
#include "vdbmarch/pipeline/sequence/FramePattern.h"

namespace vdbmarch {

SequencePatterns patternsOf(const SequenceRequest& r) {
    return {FramePattern::parse(r.render.scene.vdb, "input"), FramePattern::parse(r.render.output, "-o"),
            FramePattern::parse(r.render.preview, "--preview"), FramePattern::parse(r.render.deep, "--deep")};
}

bool outputsComplete(const RenderRequest& r) {
    const PixelWindow w = r.options.window.resolve(r.scene.camera.width, r.scene.camera.height);
    std::vector<std::string> channels = Image::beauty();
    for (std::string& c : r.options.layers.channels()) channels.push_back(std::move(c));
    return isCompleteExr(r.output, {w.x0, w.y0, w.width(), w.height(), r.scene.camera.width, r.scene.camera.height,
                                    std::move(channels)}) &&
           (r.deep.empty() || isCompleteDeepExr(r.deep, {w.x0, w.y0, w.width(), w.height(), r.scene.camera.width,
                                                         r.scene.camera.height, {}},
                                                  r.deepOpacity)) &&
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
    const SequencePatterns p = patternsOf(request);
    // A file that exists under the very name is a still, whatever characters it holds.
    std::error_code ec;
    const bool literalInput = std::filesystem::is_regular_file(request.render.scene.vdb, ec);
    return (p.input.hasField() && !literalInput) || p.output.hasField();
}

std::vector<int> planFrames(const SequenceRequest& request, const SequenceLog& log) {
    const SequencePatterns p = patternsOf(request);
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
        if (!request.render.deep.empty() && !p.deep.hasField())
            throw usageError(fmt::format("--deep {}: {} frames need a frame field in the deep output too",
                                         request.render.deep, frames.size()));
    }
    return frames;
}

void requireLogApart(const std::string& log, const std::vector<NamedFile>& outputs,
                     const std::vector<NamedFile>& inputs) {
    if (log.empty()) return;
    requireDistinctFiles({{"--log-file", log}}, inputs);
    std::vector<NamedFile> written = outputs;
    written.push_back({"--log-file", log});  // last: the error names the log as the culprit
    requireDistinctFiles(written, {});
    std::vector<NamedFile> files = outputs;
    files.insert(files.end(), inputs.begin(), inputs.end());
    const std::string name = normalisedPath(log);
    for (std::size_t i = 0; i < files.size(); ++i) {
        const NamedFile& f = files[i];
        std::optional<FramePattern> pattern;
        try {
            pattern = FramePattern::parse(normalisedPath(f.path), f.role);
        } catch (const Error&) {
            continue;  // two fields: refused, naming the flag, once the request is read
        }
        if (!pattern->hasField()) continue;
        if (const int frame = pattern->match(name); frame >= 0)
            throw usageError(fmt::format("--log-file '{}' is the file of frame {} of {} '{}': {}", shownPath(log),
                                         frame, f.role, shownPath(f.path),
                                         i < outputs.size() ? "every file a run writes must be a file of its own"
                                                            : "a run never writes over a file it reads"));
    }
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

}  // namespace vdbmarch
