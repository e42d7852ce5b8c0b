#include "vdbmarch/core/ClosestName.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>

namespace vdbmarch {

namespace {

/// Neighbours on a QWERTY keyboard: the likeliest typos, used to break ties.
bool keyNeighbours(char a, char b) {
    static const char* rows[] = {"1234567890", "qwertyuiop", "asdfghjkl", "zxcvbnm"};
    int ra = -1, ca = 0, rb = -1, cb = 0;
    for (int r = 0; r < 4; ++r) {
        if (const char* p = std::strchr(rows[r], a); a && p) ra = r, ca = static_cast<int>(p - rows[r]);
        if (const char* p = std::strchr(rows[r], b); b && p) rb = r, cb = static_cast<int>(p - rows[r]);
    }
    if (ra < 0 || rb < 0) return false;
    if (ra == rb) return std::abs(ca - cb) == 1;
    if (ra > rb) std::swap(ra, rb), std::swap(ca, cb);  // a is now on the upper row
    return rb == ra + 1 && (ca == cb || ca == cb + 1);  // rows are staggered to the right
}

/// Case-insensitive edit distance, in tenths: substituting a neighbouring key costs 9,
/// so that "sigma_x" suggests "sigma_s" (x is next to s) rather than "sigma_a".
size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = 10 * j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diag = row[0];
        row[0] = 10 * i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const char x = static_cast<char>(std::tolower(static_cast<unsigned char>(a[i - 1])));
            const char y = static_cast<char>(std::tolower(static_cast<unsigned char>(b[j - 1])));
            const size_t sub = x == y ? 0 : (keyNeighbours(x, y) ? 9 : 10);
            const size_t next = std::min({row[j] + 10, row[j - 1] + 10, diag + sub});
            diag = row[j];
            row[j] = next;
        }
    }
    return row[b.size()];
}

}  // namespace

std::string closestName(const std::string& name, const std::vector<std::string>& known) {
    return *std::min_element(known.begin(), known.end(), [&](const auto& a, const auto& b) {
        return editDistance(name, a) < editDistance(name, b);
    });
}

std::string closeName(const std::string& name, const std::vector<std::string>& known, std::size_t maxEdits) {
    if (known.empty()) return {};
    const std::string best = closestName(name, known);
    return editDistance(name, best) <= 10 * maxEdits ? best : std::string();
}

}  // namespace vdbmarch
