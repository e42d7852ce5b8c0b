/// @file SceneFlags.cpp
/// Flag values are parsed strictly: a silently half-read "1,,2" would render the wrong scene.
#include "vdbmarch/pipeline/scene/SceneFlags.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <type_traits>
#include <variant>
#include <vector>

#include <fmt/format.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/scene/SceneCheck.h"

namespace vdbmarch {
namespace {

using scenecheck::printable;

[[noreturn]] void bad(const std::string& flag, const std::string& text, const std::string& expected) {
    throw usageError(fmt::format("{} '{}' is not {}", flag, printable(text), expected));
}

std::string trimmed(const std::string& s) {
    const size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

/// Only digits, sign, point and exponent: strtod alone would also accept "0x1p3", "inf"
/// and "nan". (strtod reads the C locale's decimal point; the tools never call setlocale.)
bool toDouble(const std::string& token, double& out) {
    const std::string s = trimmed(token);
    if (s.empty() || s.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return end == s.c_str() + s.size() && std::isfinite(out);
}

/// Comma-separated finite numbers; empty parts fail, so "1,,2" and "1,2," are rejected.
bool toNumbers(const std::string& text, std::vector<double>& out) {
    out.clear();
    size_t start = 0;
    while (true) {
        const size_t comma = text.find(',', start);
        double v = 0;
        if (!toDouble(text.substr(start, comma - start), v)) return false;
        out.push_back(v);
        if (comma == std::string::npos) return true;
        start = comma + 1;
    }
}

/// Decimal digits only (no sign, no exponent), at most 9 of them so that long long holds it.
bool toCount(const std::string& s, long long& out) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    out = std::strtoll(s.c_str(), nullptr, 10);
    return true;
}

}  // namespace

double parseNumberFlag(const std::string& flag, const std::string& text) {
    double v = 0;
    if (!toDouble(text, v)) bad(flag, text, "a finite number");
    return v;
}

long long parseIntegerFlag(const std::string& flag, const std::string& text, long long lo, long long hi) {
    const std::string s = trimmed(text);
    const size_t digits = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
    if (s.size() == digits || s.find_first_not_of("0123456789", digits) != std::string::npos)
        bad(flag, text, "an integer");
    errno = 0;
    const long long v = std::strtoll(s.c_str(), nullptr, 10);
    if (errno == ERANGE || v < lo || v > hi)
        throw usageError(fmt::format("{} {} is out of range [{}, {}]", flag, s, lo, hi));
    return v;
}

Vec3 parseVec3Flag(const std::string& flag, const std::string& text) {
    std::vector<double> v;
    if (!toNumbers(text, v) || v.size() != 3) bad(flag, text, "x,y,z (three finite numbers)");
    return {v[0], v[1], v[2]};
}

Rgb parseRgbFlag(const std::string& flag, const std::string& text) {
    std::vector<double> v;
    if (!toNumbers(text, v) || (v.size() != 1 && v.size() != 3)) bad(flag, text, "r,g,b or one finite number");
    return v.size() == 1 ? Rgb(v[0]) : Rgb(v[0], v[1], v[2]);
}

namespace {

/// Each parameter three numbers but a power given last, which may be one (grey).
template <class Spec>
Spec lightFromFlag(const std::string& text) {
    constexpr auto params = Spec::params();
    const std::size_t full = 3 * params.size();
    const bool greyLast = params.back().kind == LightParamKind::Power;
    std::vector<double> v;
    if (!toNumbers(text, v) || !(v.size() == full || (greyLast && v.size() == full - 2)))
        bad(Spec::kFlag, text, Spec::kFlagFormat);
    Spec l;
    std::size_t at = 0;
    for (const auto& param : params) {
        const Vec3 x = v.size() - at == 1 ? Vec3(v[at]) : Vec3(v[at], v[at + 1], v[at + 2]);
        at += 3;
        if (param.kind == LightParamKind::Direction && x == Vec3(0))
            throw usageError(fmt::format("{} '{}' has a zero direction", Spec::kFlag, printable(text)));
        if (param.kind == LightParamKind::Power && minComponent(x) < 0)
            throw usageError(fmt::format("{} '{}' has a negative {}", Spec::kFlag, printable(text), param.key));
        l.*param.member = x;
    }
    return l;
}

}  // namespace

LightSpec parseLightFlag(std::size_t type, const std::string& text) {
    LightSpec l = std::visit([&](const auto& d) -> LightSpec { return lightFromFlag<std::decay_t<decltype(d)>>(text); },
                             defaultLight(type));
    normalizeLightDirs(l);
    return l;
}

std::pair<int, int> parseResFlag(const std::string& flag, const std::string& text) {
    const std::string s = trimmed(text);
    const size_t x = s.find_first_of("xX");
    long long w = 0, h = 0;
    const bool ok = x != std::string::npos && toCount(s.substr(0, x), w) && toCount(s.substr(x + 1), h) &&
                    w >= 1 && h >= 1 && w <= kMaxResolution && h <= kMaxResolution;
    if (!ok) bad(flag, text, fmt::format("WxH with W and H integers in [1, {}]", kMaxResolution));
    return {static_cast<int>(w), static_cast<int>(h)};
}

}  // namespace vdbmarch
