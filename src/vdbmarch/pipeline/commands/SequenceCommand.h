#pragma once
/// @file SequenceCommand.h
/// `vdbmarch render` over frames: input, output and preview paths with a frame field
/// (FramePattern), rendered one after another, each frame atomic. A failed frame is
/// reported and the run goes on (unless failFast); docs/pipeline.md.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "vdbmarch/pipeline/commands/RenderCommand.h"
#include "vdbmarch/pipeline/io/DistinctFiles.h"
#include "vdbmarch/pipeline/sequence/FramePattern.h"

namespace vdbmarch {

/// How the default camera follows a sequence.
struct Framing {
    enum class Kind {
        First,  ///< frames the first rendered frame's medium and keeps that camera
        Each,   ///< frames every frame's own medium
        Frame,  ///< frames `frame`'s medium (rendered or not): what the tasks of one
                ///< sequence split over a farm share, so each frames as one run would
    };
    Kind kind = Kind::First;
    int frame = 0;
};

/// @brief "first", "each" or a frame number, else a usage error naming `what`.
Framing parseFraming(const std::string& text, const std::string& what);

struct SequenceRequest {
    RenderRequest render;  ///< scene.vdb, output and preview may hold frame fields
    std::string frames;    ///< FrameList text; empty: the scene's, else the input's files on disk
    bool skipExisting = false;  ///< leave frames whose EXR (and preview) are complete alone
    bool failFast = false;      ///< stop at the first failed frame
    Framing framing;
};

struct FrameOutcome {
    enum class Status { Rendered, Skipped, Failed };
    int frame = 0;
    std::string input, output;
    Status status = Status::Rendered;
    int exitCode = 0;     ///< Error::exitCode() of a failure
    std::string error;    ///< its message
    RenderSummary summary;  ///< of a rendered frame
};

/// @brief Callbacks of a sequence, besides RenderLog's (which each frame's render gets).
struct SequenceLog {
    RenderLog render;
    std::function<void(const std::string&)> info;  ///< a note for the log (e.g. the framing), may be null
    /// Before frame `index` (0-based) of `count`, and after it with its outcome.
    std::function<void(std::size_t index, std::size_t count, const FrameOutcome&)> frameStart, frameEnd;
};

struct SequenceResult {
    std::vector<FrameOutcome> frames;  ///< those attempted, in order
    std::size_t planned = 0;           ///< frames the run was asked for
    double seconds = 0;

    /// @brief 0 when every planned frame rendered or was skipped, else the first failure's code.
    int exitCode() const;
    /// @brief E.g. "8 frames: 6 rendered, 1 skipped, 1 failed (1005) in 12.3 s".
    std::string summary() const;
};

/// @brief The frame fields of a request's input, output and preview paths.
struct SequencePatterns {
    FramePattern input, output, preview, deep;
};
SequencePatterns patternsOf(const SequenceRequest& request);

/// @brief Whether `request`'s EXR is complete on disk with the channels asked for, its deep
/// EXR too if asked, and its preview, if asked, exists: what --skip-existing leaves alone.
bool outputsComplete(const RenderRequest& request);

/// @brief Whether the request names a sequence: a frame field in the input or the output,
/// or frames given (flag or scene). Otherwise runRender renders it as a still.
bool isSequence(const SequenceRequest& request);

/// @brief The frames to render, in order: --frames, else the scene's `frames`, else the
/// input's files on disk (gaps reported through `log.render.warning`). Throws usageError
/// when outputs would collide (several frames and no field in -o or --preview) or there
/// are no frames.
std::vector<int> planFrames(const SequenceRequest& request, const SequenceLog& log);

/// @brief Before `log` (--log-file) is opened, and so before the frames are known: throws
/// usageError when it is one of `outputs` (-o, --preview, --deep) or `inputs` (the input,
/// the scene file) or, for one holding a frame field, that file of some frame. Opening it
/// would append to an image or an input.
void requireLogApart(const std::string& log, const std::vector<NamedFile>& outputs,
                     const std::vector<NamedFile>& inputs);

/// @brief Renders the frames (SequenceRun.cpp, in the volume module); usage errors common to every frame are thrown before the
/// first (flags, paths, scene checks), a frame's own failure is its outcome.
SequenceResult runSequence(SequenceRequest request, const SequenceLog& log);

}  // namespace vdbmarch
