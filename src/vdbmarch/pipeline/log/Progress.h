#pragma once
/// @file Progress.h
/// Progress of a long render, for the user: the report interval
/// (`$VDBMARCH_PROGRESS_INTERVAL`) and the text of each report, one line per report or, on
/// a terminal, one line rewritten in place. The library makes the text; the CLI writes it.
#include <cstddef>
#include <string>

#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {

inline constexpr const char* kProgressIntervalEnv = "VDBMARCH_PROGRESS_INTERVAL";
inline constexpr double kDefaultProgressInterval = 10.0;       ///< seconds
inline constexpr double kTerminalProgressInterval = 1.0;     ///< seconds, on a terminal when unset
inline constexpr double kMinProgressInterval = 0.001;           ///< seconds
inline constexpr double kMaxProgressInterval = 86400.0;         ///< seconds

/// @brief Seconds between progress reports: `$VDBMARCH_PROGRESS_INTERVAL` when set and not
/// empty, a decimal number of seconds in [0.001, 86400] (e.g. 0.5, 30, 1e-2), else 10.
/// Anything else is a usage error naming the variable and its value.
double progressIntervalSeconds();

/// @brief "12.3 s" below a minute, "4 min 05 s" below an hour, else "2 h 03 min".
std::string describeDuration(double seconds);

/// @brief One report without prefix, e.g. "render 42% (1234/2940 tiles), 12.3 s elapsed,
/// ETA 17.0 s" or "light cache 40% (...)". The percentage is rounded down, so 100% means
/// done = total.
std::string describeProgress(const RenderProgress& p);

/// @brief The bytes to write to stderr for successive reports, prefixed "vdbmarch: " like
/// the other `-v` lines. Off a terminal each report is a line of its own; on a terminal a
/// phase is one line rewritten with '\r' (padded over the longer previous text) and ended
/// with '\n' by its report at done = total.
class ProgressText {
public:
    explicit ProgressText(bool terminal) : mTerminal(terminal) {}

    /// @brief What to write for report `p`.
    std::string update(const RenderProgress& p);

    /// @brief Text put before each report, e.g. "frame 3/8 (1003): "; empty for a still.
    void setContext(std::string context) { mContext = std::move(context); }

    /// @brief "\n" when a terminal line is still open (before any other output, e.g. an
    /// error after an interrupted phase), else "".
    std::string close();

private:
    bool mTerminal;
    std::string mContext;
    std::size_t mOpenWidth = 0;  ///< characters of the open terminal line, 0 when none
};

}  // namespace vdbmarch
