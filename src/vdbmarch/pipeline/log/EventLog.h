#pragma once
/// @file EventLog.h
/// What a render tells the people and programs watching it: warnings, errors, frames,
/// progress and a summary, as text lines for a person or one JSON object a line for a
/// farm (schema in docs/pipeline.md), plus Alfred's `ALF_PROGRESS n%` lines that Tractor,
/// OpenCue and Deadline parse. The CLI owns the streams; this class only formats.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

#include "vdbmarch/pipeline/log/Progress.h"
#include "vdbmarch/pipeline/commands/SequenceCommand.h"

namespace vdbmarch {

enum class LogFormat { Text, Json };
/// How progress is shown: `line` = ProgressText (in place on a terminal), `alfred` =
/// ALF_PROGRESS lines on stdout, `none`; `auto` = line when the log is a terminal, with -v,
/// and in a JSON log (as `progress` events).
enum class ProgressStyle { Auto, Line, Alfred, None };

LogFormat parseLogFormat(const std::string& text, const std::string& what);
ProgressStyle parseProgressStyle(const std::string& text, const std::string& what);

class EventLog {
public:
    /// @param log  where events go (stderr or the --log-file), never null
    /// @param progress  where ALF_PROGRESS lines go (stdout)
    /// @param terminal  whether `log` is a terminal (progress lines are then rewritten in place)
    EventLog(LogFormat format, std::FILE* log, std::FILE* progress, ProgressStyle style, bool terminal, bool verbose);

    bool showsProgress() const { return mStyle == ProgressStyle::Line || mStyle == ProgressStyle::Alfred; }
    bool verbose() const { return mVerbose; }

    /// @brief The run begins: vdbmarch's version and what it was asked (JSON only).
    void start(const std::string& command);
    void warning(const std::string& message);
    void info(const std::string& message);    ///< always logged (a sequence's framing)
    void detail(const std::string& message);  ///< -v only
    void error(const std::string& message, int exitCode);
    void progress(const RenderProgress& p);
    void frameStart(std::size_t index, std::size_t count, const FrameOutcome& frame);
    void frameEnd(std::size_t index, std::size_t count, const FrameOutcome& frame);
    /// @brief The run's last event: a sequence's counts, or a still's exit code.
    void summary(const SequenceResult* sequence, int exitCode, double seconds);

    /// @brief A SequenceLog writing here.
    SequenceLog sequenceLog();

private:
    void emit(const std::string& line);  ///< one line to the log, the progress line closed first
    /// @brief A JSON event: {"time", "event", then `fields`' members}, as one line.
    void emitJson(const char* event, const nlohmann::ordered_json& fields);
    void alfred(double fraction);

    LogFormat mFormat;
    std::FILE* mLog;
    std::FILE* mProgressOut;
    ProgressStyle mStyle;
    bool mVerbose;
    ProgressText mText;
    std::optional<std::size_t> mIndex;  ///< the frame being rendered, of mCount
    std::size_t mCount = 0;
    int mFrame = 0;
    int mLastPercent = -1;  ///< ALF_PROGRESS printed last
    bool mCacheSeen = false;  ///< the frame has a light-cache phase
    std::chrono::steady_clock::time_point mStart = std::chrono::steady_clock::now();
};

}  // namespace vdbmarch
