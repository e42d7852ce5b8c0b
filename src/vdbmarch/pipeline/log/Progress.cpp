#include "vdbmarch/pipeline/log/Progress.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include <fmt/format.h>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {

double progressIntervalSeconds() {
    const char* env = std::getenv(kProgressIntervalEnv);
    if (!env || !*env) return kDefaultProgressInterval;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    // The whole text must be the number (strtod would skip leading blanks); no inf or nan.
    const bool plain = env[0] != ' ' && env[0] != '\t' && end && *end == '\0' && errno == 0 && std::isfinite(v);
    if (!plain || v < kMinProgressInterval || v > kMaxProgressInterval)
        throw usageError(fmt::format("{}='{}' is not a number of seconds in [{:g}, {:g}] (e.g. 0.5 or 30)",
                                     kProgressIntervalEnv, singleLine(env, 60), kMinProgressInterval,
                                     kMaxProgressInterval));
    return v;
}

std::string describeDuration(double seconds) {
    if (!(seconds >= 0)) return "?";
    if (seconds < 59.95) return fmt::format("{:.1f} s", seconds);
    const auto whole = static_cast<long long>(std::llround(std::min(seconds, 1e15)));
    if (whole < 3600) return fmt::format("{} min {:02} s", whole / 60, whole % 60);
    return fmt::format("{} h {:02} min", whole / 3600, (whole % 3600) / 60);
}

std::string describeProgress(const RenderProgress& p) {
    const bool cache = p.phase == RenderProgress::Phase::LightCache;
    const double f = p.fraction();
    // Rounded down, and below 100 until the last item.
    int percent = int(std::floor(100.0 * f));
    if (p.done < p.total && percent > 99) percent = 99;
    if (p.done >= p.total) percent = 100;
    return fmt::format("{} {}% ({}/{} {}), {} elapsed, ETA {}", cache ? "light cache" : "render", percent, p.done,
                       p.total, cache ? "shadow rays" : "tiles", describeDuration(p.elapsedSeconds),
                       p.etaSeconds < 0 ? std::string("unknown") : describeDuration(p.etaSeconds));
}

std::string ProgressText::update(const RenderProgress& p) {
    const std::string line = "vdbmarch: " + mContext + describeProgress(p);
    if (!mTerminal) return line + "\n";
    std::string out = "\r" + line;
    if (mOpenWidth > line.size()) out += std::string(mOpenWidth - line.size(), ' ');
    if (p.done >= p.total) {
        out += "\n";
        mOpenWidth = 0;
    } else {
        mOpenWidth = line.size();
    }
    return out;
}

std::string ProgressText::close() {
    if (mOpenWidth == 0) return "";
    mOpenWidth = 0;
    return "\n";
}

}  // namespace vdbmarch
