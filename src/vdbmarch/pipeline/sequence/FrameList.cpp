#include "vdbmarch/pipeline/sequence/FrameList.h"

#include <fmt/format.h>

#include <algorithm>
#include <unordered_set>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/sequence/FramePattern.h"

namespace vdbmarch {
namespace {

/// A frame number: 1 to 9 decimal digits, nothing else (no sign, no spaces).
bool readFrame(const std::string& s, std::size_t& i, int& frame) {
    const std::size_t start = i;
    long long v = 0;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9' && i - start < 10) v = v * 10 + (s[i++] - '0');
    if (i == start || i - start > 9) return false;
    frame = int(v);
    return true;
}

/// Runs of +1 in `frames` (in their order) as "a-b", single frames as "f", joined by `sep`.
std::string runsText(const std::vector<int>& frames, const char* sep) {
    std::string out;
    for (std::size_t i = 0; i < frames.size();) {
        std::size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
        out += (out.empty() ? "" : sep) +
               (j == i ? fmt::format("{}", frames[i]) : fmt::format("{}-{}", frames[i], frames[j]));
        i = j + 1;
    }
    return out;
}

}  // namespace

std::vector<int> parseFrameList(const std::string& text, const std::string& what) {
    if (text.empty()) throw usageError(fmt::format("{}: empty frame list; expected e.g. 1001-1240, 1-100x4 or 1,5,9-12", what));
    std::vector<int> frames;
    std::unordered_set<int> seen;
    std::size_t begin = 0;
    while (begin <= text.size()) {
        const std::size_t end = std::min(text.find(',', begin), text.size());
        const std::string item = text.substr(begin, end - begin);
        const auto bad = [&](const std::string& why) {
            return usageError(fmt::format("{} '{}': item '{}' {}; expected F, A-B or A-BxS with frames in [0, {}]", what,
                                          text, item, why, kMaxFrame));
        };
        std::size_t i = 0;
        int a = 0, b = 0, step = 1;
        if (!readFrame(item, i, a)) throw bad("does not start with a frame number");
        b = a;
        if (i < item.size() && item[i] == '-') {
            ++i;
            if (!readFrame(item, i, b)) throw bad("has no frame after '-'");
            if (b < a) throw bad("ends before it starts");
            if (i < item.size() && item[i] == 'x') {
                ++i;
                if (!readFrame(item, i, step) || step < 1) throw bad("has no step of at least 1 after 'x'");
            }
        }
        if (i != item.size()) throw bad("has extra text");
        for (long long f = a; f <= b; f += step) {
            if (seen.insert(int(f)).second) frames.push_back(int(f));
            if (frames.size() > kMaxFrames)
                throw usageError(fmt::format("{} '{}': more than {} frames", what, text, kMaxFrames));
        }
        begin = end + 1;
    }
    return frames;
}

std::string frameListText(const std::vector<int>& frames) { return runsText(frames, ","); }

std::string describeFrames(std::vector<int> frames) {
    std::sort(frames.begin(), frames.end());
    return runsText(frames, ", ");
}

std::string describeGaps(const std::vector<int>& present) {
    std::string out;
    for (std::size_t i = 0; i + 1 < present.size(); ++i) {
        const long long a = present[i] + 1LL, b = present[i + 1] - 1LL;
        if (a > b) continue;
        out += (out.empty() ? "" : ", ") + (a == b ? fmt::format("{}", a) : fmt::format("{}-{}", a, b));
    }
    return out;
}

}  // namespace vdbmarch
