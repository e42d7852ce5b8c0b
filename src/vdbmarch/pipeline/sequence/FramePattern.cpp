#include "vdbmarch/pipeline/sequence/FramePattern.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "vdbmarch/core/Error.h"

namespace vdbmarch {
namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }

struct Field {
    std::size_t at = 0, length = 0;
    int pad = 0;
};

/// The field starting at `i`, if one does (length 0 otherwise).
Field fieldAt(const std::string& s, std::size_t i) {
    Field f;
    f.at = i;
    if (s[i] == '#') {
        std::size_t j = i;
        while (j < s.size() && s[j] == '#') ++j;
        f.length = j - i;
        f.pad = int(j - i);
    } else if (s[i] == '%') {
        std::size_t j = i + 1;
        if (j < s.size() && s[j] == '0') {
            std::size_t k = j + 1;
            while (k < s.size() && isDigit(s[k])) ++k;
            if (k > j + 1 && k < s.size() && s[k] == 'd' && k - j - 1 <= 2) {
                f.pad = std::stoi(s.substr(j + 1, k - j - 1));
                f.length = k + 1 - i;
            }
        } else if (j < s.size() && s[j] == 'd') {
            f.length = 2;
        }
    } else if (s[i] == '$' && i + 1 < s.size() && s[i + 1] == 'F') {
        std::size_t j = i + 2;
        while (j < s.size() && isDigit(s[j]) && j - i - 2 < 2) ++j;
        const bool variable = j < s.size() && (std::isalpha(static_cast<unsigned char>(s[j])) || s[j] == '_' ||
                                               (j == i + 4 && isDigit(s[j])));
        if (!variable) {
            f.length = j - i;
            f.pad = j > i + 2 ? std::stoi(s.substr(i + 2, j - i - 2)) : 0;
        }
    }
    return f;
}

}  // namespace

FramePattern FramePattern::parse(const std::string& path, const std::string& what) {
    FramePattern p;
    p.mText = path;
    // `#` is a field only in the file name: folders such as "take#2/" stay literal.
    const std::size_t slash = path.rfind('/');
    const std::size_t nameAt = slash == std::string::npos ? 0 : slash + 1;
    for (std::size_t i = 0; i < path.size();) {
        if (path[i] == '#' && i < nameAt) {
            ++i;
            continue;
        }
        if (path[i] == '%' && i + 1 < path.size() && path[i + 1] == '%') {  // printf's literal %
            i += 2;
            continue;
        }
        const Field f = fieldAt(path, i);
        if (f.length == 0) {
            ++i;
            continue;
        }
        if (p.mFieldLength > 0)
            throw usageError(fmt::format("{} '{}': more than one frame field ('{}' and '{}'); use one", what, path,
                                         path.substr(p.mFieldAt, p.mFieldLength), path.substr(f.at, f.length)));
        p.mFieldAt = f.at;
        p.mFieldLength = f.length;
        p.mPad = f.pad;
        i += f.length;
    }
    return p;
}

std::string FramePattern::at(int frame) const {
    if (!hasField()) return mText;
    return mText.substr(0, mFieldAt) + fmt::format("{:0{}d}", frame, std::max(mPad, 1)) +
           mText.substr(mFieldAt + mFieldLength);
}

int FramePattern::match(const std::string& path) const {
    if (!hasField()) return -1;
    const std::size_t tail = mText.size() - mFieldAt - mFieldLength;
    if (path.size() < mFieldAt + tail + 1 || path.compare(0, mFieldAt, mText, 0, mFieldAt) != 0 ||
        path.compare(path.size() - tail, tail, mText, mFieldAt + mFieldLength, tail) != 0)
        return -1;
    const std::string digits = path.substr(mFieldAt, path.size() - tail - mFieldAt);
    if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), isDigit)) return -1;
    const int frame = std::stoi(digits);
    return at(frame) == path ? frame : -1;
}

std::vector<int> FramePattern::framesOnDisk(const std::string& what) const {
    namespace fs = std::filesystem;
    const fs::path full(mText);
    const std::string name = full.filename().string();
    if (mFieldAt + mFieldLength <= mText.size() - name.size())
        throw usageError(fmt::format("{} '{}': the frame field is in a folder name; give --frames to name the frames",
                                     what, mText));
    const fs::path dir = full.parent_path().empty() ? fs::path(".") : full.parent_path();
    const FramePattern inName = parse(name, what);
    std::vector<int> frames;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const int f = inName.match(it->path().filename().string());
        if (f >= 0) frames.push_back(f);
    }
    std::sort(frames.begin(), frames.end());
    frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
    return frames;
}

}  // namespace vdbmarch
