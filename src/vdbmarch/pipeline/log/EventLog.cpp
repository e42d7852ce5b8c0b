#include "vdbmarch/pipeline/log/EventLog.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <ctime>

#include "vdbmarch/pipeline/commands/Versions.h"
#include "vdbmarch/core/Error.h"

namespace vdbmarch {
namespace {

using ojson = nlohmann::ordered_json;

/// UTC with milliseconds, e.g. 2026-12-18T03:04:05.678Z.
std::string utcNow() {
    const auto now = std::chrono::system_clock::now();
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
    return fmt::format("{}.{:03d}Z", buf, int(ms));
}

const char* statusName(FrameOutcome::Status s) {
    switch (s) {
        case FrameOutcome::Status::Rendered: return "rendered";
        case FrameOutcome::Status::Skipped: return "skipped";
        case FrameOutcome::Status::Failed: return "failed";
    }
    return "failed";
}

/// Invalid UTF-8 (a file name) becomes U+FFFD rather than an exception.
std::string dump(const ojson& j) { return j.dump(-1, ' ', false, ojson::error_handler_t::replace); }

}  // namespace

LogFormat parseLogFormat(const std::string& text, const std::string& what) {
    if (text == "text") return LogFormat::Text;
    if (text == "json") return LogFormat::Json;
    throw usageError(fmt::format("{} '{}': expected text or json", what, text));
}

ProgressStyle parseProgressStyle(const std::string& text, const std::string& what) {
    if (text == "auto") return ProgressStyle::Auto;
    if (text == "line") return ProgressStyle::Line;
    if (text == "alfred") return ProgressStyle::Alfred;
    if (text == "none") return ProgressStyle::None;
    throw usageError(fmt::format("{} '{}': expected auto, line, alfred or none", what, text));
}

EventLog::EventLog(LogFormat format, std::FILE* log, std::FILE* progress, ProgressStyle style, bool terminal,
                   bool verbose)
    : mFormat(format), mLog(log), mProgressOut(progress), mStyle(style), mVerbose(verbose),
      mText(terminal && format == LogFormat::Text) {
    // A JSON log is read by a program, which wants the progress events too.
    if (mStyle == ProgressStyle::Auto)
        mStyle = terminal || verbose || format == LogFormat::Json ? ProgressStyle::Line : ProgressStyle::None;
}

void EventLog::emit(const std::string& line) {
    const std::string close = mText.close();
    std::fputs((close + line + "\n").c_str(), mLog);
    std::fflush(mLog);
}

void EventLog::emitJson(const char* event, const ojson& fields) {
    ojson j = ojson::object();
    j["time"] = utcNow();
    j["event"] = event;
    if (mIndex) j["frame"] = mFrame;
    for (auto it = fields.begin(); it != fields.end(); ++it) j[it.key()] = it.value();
    emit(dump(j));
}

void EventLog::start(const std::string& command) {
    if (mFormat != LogFormat::Json) return;
    emitJson("start", ojson({{"version", VDBMARCH_VERSION}, {"versions", versionLine()}, {"command", command}}));
}

void EventLog::warning(const std::string& message) {
    if (mFormat == LogFormat::Json) return emitJson("warning", ojson({{"message", message}}));
    emit("vdbmarch: warning: " + singleLine(message));
}

void EventLog::info(const std::string& message) {
    if (mFormat == LogFormat::Json) return emitJson("info", ojson({{"message", message}}));
    emit("vdbmarch: " + message);
}

void EventLog::detail(const std::string& message) {
    if (mVerbose) info(message);
}

void EventLog::error(const std::string& message, int exitCode) {
    // A --log-file keeps everything, but the job's own stderr still says why it failed.
    if (mLog != stderr) std::fprintf(stderr, "vdbmarch: error: %s\n", singleLine(message, 4000).c_str());
    if (mFormat == LogFormat::Json)
        return emitJson("error", ojson({{"message", singleLine(message, 4000)}, {"exit_code", exitCode}}));
    emit("vdbmarch: error: " + singleLine(message, 4000));
}

void EventLog::progress(const RenderProgress& p) {
    // One rising fraction for the frame: a light-cache phase, when there is one, counts
    // as its first kCacheShare (the 8K sphere spends 34 % of its time there).
    constexpr double kCacheShare = 0.3;
    double fraction = p.fraction();
    if (p.phase == RenderProgress::Phase::LightCache) {
        mCacheSeen = true;
        fraction *= kCacheShare;
    } else if (mCacheSeen) {
        fraction = kCacheShare + (1.0 - kCacheShare) * fraction;
    }
    if (mIndex && mCount > 0) fraction = (double(*mIndex) + fraction) / double(mCount);
    if (mStyle == ProgressStyle::Alfred) alfred(fraction);
    if (mStyle != ProgressStyle::Line) return;
    if (mFormat == LogFormat::Json) {
        emitJson("progress", ojson({{"phase", p.phase == RenderProgress::Phase::LightCache ? "light_cache" : "render"},
                                   {"done", p.done},
                                   {"total", p.total},
                                   {"elapsed_seconds", p.elapsedSeconds},
                                   {"eta_seconds", p.etaSeconds < 0 ? ojson() : ojson(p.etaSeconds)},
                                   {"sequence_fraction", fraction}}));
        return;
    }
    std::fputs(mText.update(p).c_str(), mLog);
    std::fflush(mLog);
}

void EventLog::alfred(double fraction) {
    const int percent = std::min(100, std::max(0, int(std::floor(100.0 * fraction))));
    if (percent <= mLastPercent) return;
    mLastPercent = percent;
    std::fprintf(mProgressOut, "ALF_PROGRESS %d%%\n", percent);
    std::fflush(mProgressOut);
}

void EventLog::frameStart(std::size_t index, std::size_t count, const FrameOutcome& frame) {
    mIndex = index;
    mCount = count;
    mCacheSeen = false;
    mFrame = frame.frame;
    mText.setContext(fmt::format("frame {} [{}/{}]: ", frame.frame, index + 1, count));
    if (mFormat == LogFormat::Json)
        emitJson("frame_start", ojson({{"index", index}, {"count", count}, {"input", frame.input}, {"output", frame.output}}));
    if (mStyle == ProgressStyle::Alfred) alfred(double(index) / double(count));
}

void EventLog::frameEnd(std::size_t index, std::size_t count, const FrameOutcome& frame) {
    const RenderStats& st = frame.summary.stats;
    if (mFormat == LogFormat::Json) {
        ojson j = {{"index", index}, {"count", count}, {"status", statusName(frame.status)}, {"output", frame.output}};
        if (frame.status == FrameOutcome::Status::Rendered) {
            j["seconds"] = frame.summary.seconds;
            j["light_cache_seconds"] = st.lightCacheSeconds;
            j["render_seconds"] = st.renderSeconds;
            j["camera_rays"] = st.cameraRays;
            j["samples"] = st.samples;
            j["shadow_samples"] = st.shadowSamples;
            j["traversal"] = st.traversal.dense ? "dda" : "hdda";
        }
        if (frame.status == FrameOutcome::Status::Failed) {
            j["exit_code"] = frame.exitCode;
            j["error"] = singleLine(frame.error, 4000);
        }
        emitJson("frame_end", ojson(j));
    } else if (frame.status == FrameOutcome::Status::Failed) {
        emit(fmt::format("vdbmarch: error: frame {} [{}/{}]: {}", frame.frame, index + 1, count,
                         singleLine(frame.error, 4000)));
    } else {
        // The sequence so far: its share done, elapsed time and an ETA from the mean frame.
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count();
        const double eta = elapsed / double(index + 1) * double(count - index - 1);
        emit(fmt::format("vdbmarch: frame {} [{}/{}]: {} {}{}; sequence {}%, {} elapsed, ETA {}", frame.frame,
                         index + 1, count,
                         frame.status == FrameOutcome::Status::Skipped ? "skipped, complete:" : "rendered", frame.output,
                         frame.status == FrameOutcome::Status::Skipped
                             ? std::string()
                             : fmt::format(" in {}", describeDuration(frame.summary.seconds)),
                         (index + 1) * 100 / count, describeDuration(elapsed), describeDuration(eta)));
    }
    if (mStyle == ProgressStyle::Alfred) alfred(double(index + 1) / double(count));
    mIndex.reset();
    mText.setContext("");
}

void EventLog::summary(const SequenceResult* sequence, int exitCode, double seconds) {
    if (mStyle == ProgressStyle::Alfred && exitCode == 0) alfred(1.0);
    if (mFormat == LogFormat::Json) {
        ojson j = {{"exit_code", exitCode}, {"seconds", seconds}};
        if (sequence) {
            std::vector<int> rendered, skipped, failed;
            for (const FrameOutcome& f : sequence->frames)
                (f.status == FrameOutcome::Status::Rendered  ? rendered
                 : f.status == FrameOutcome::Status::Skipped ? skipped
                                                              : failed)
                    .push_back(f.frame);
            j["frames"] = sequence->planned;
            j["rendered"] = rendered;
            j["skipped"] = skipped;
            j["failed"] = failed;
            j["not_attempted"] = sequence->planned - sequence->frames.size();
        }
        emitJson("summary", ojson(j));
        return;
    }
    if (!sequence) return;  // a still says nothing more than its errors
    if (exitCode == 0) emit("vdbmarch: " + sequence->summary());
    else emit("vdbmarch: error: " + sequence->summary());
}

SequenceLog EventLog::sequenceLog() {
    SequenceLog log;
    log.render.warning = [this](const std::string& m) { warning(m); };
    if (mVerbose) log.render.verbose = [this](const std::string& m) { detail(m); };
    log.info = [this](const std::string& m) { info(m); };
    log.frameStart = [this](std::size_t i, std::size_t n, const FrameOutcome& f) { frameStart(i, n, f); };
    log.frameEnd = [this](std::size_t i, std::size_t n, const FrameOutcome& f) { frameEnd(i, n, f); };
    return log;
}

}  // namespace vdbmarch
