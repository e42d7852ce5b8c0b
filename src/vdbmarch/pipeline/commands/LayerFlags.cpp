#include "vdbmarch/pipeline/commands/LayerFlags.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "vdbmarch/core/ClosestName.h"
#include "vdbmarch/core/Error.h"

namespace vdbmarch {
namespace {

std::string trimmed(const std::string& s) {
    std::size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    return s.substr(a, b - a);
}

/// "light<N>" with N decimal and no sign or leading zero: N, else −1.
long lightIndexOf(const std::string& word) {
    if (word.rfind("light", 0) != 0) return -1;
    const std::string digits = word.substr(5);
    if (digits.empty() || digits.size() > 6 ||
        digits.find_first_not_of("0123456789") != std::string::npos || (digits.size() > 1 && digits[0] == '0'))
        return -1;
    return std::stol(digits);
}

std::string lightList(std::size_t count) {
    if (count == 0) return "no lights";
    if (count == 1) return "1 light, light0";
    return fmt::format("{} lights, light0 to light{}", count, count - 1);
}

std::string rgbText(const Rgb& c) { return c.x == c.y && c.y == c.z ? fmt::format("{:g}", c.x) : fmt::format("({:g}, {:g}, {:g})", c.x, c.y, c.z); }

}  // namespace

LayerRequest parseLayers(const std::string& text, std::size_t lightCount, const std::string& what) {
    LayerRequest r;
    std::vector<std::string> known = {"light0", "all"};
    for (const TermLayer& t : kTermLayers) known.push_back(t.name);
    for (std::size_t start = 0;;) {
        const std::size_t comma = text.find(',', start);
        const std::string word = trimmed(text.substr(start, comma == std::string::npos ? comma : comma - start));
        if (word.empty())
            throw usageError(fmt::format("{} '{}': an empty name; expected a comma-separated list of {} or all", what,
                                         text, layerNamesText()));
        const auto term = std::find_if(std::begin(kTermLayers), std::end(kTermLayers),
                                       [&](const TermLayer& t) { return word == t.name; });
        if (term != std::end(kTermLayers)) {
            r.*(term->flag) = true;
        } else if (word == "all") {
            for (const TermLayer& t : kTermLayers) r.*(t.flag) = true;
            for (std::size_t l = 0; l < lightCount; ++l) r.lights.push_back(int(l));
        } else if (const long l = lightIndexOf(word); l >= 0) {
            if (std::size_t(l) >= lightCount)
                throw usageError(fmt::format("{} {}: the scene has {}", what, word, lightList(lightCount)));
            r.lights.push_back(int(l));
        } else {
            const std::string close = closeName(word == "z" ? "Z" : word, known);
            throw usageError(fmt::format("{}: unknown layer '{}'{}; expected {} or all", what, word,
                                         close.empty() ? "" : fmt::format(" (did you mean '{}'?)", close),
                                         layerNamesText()));
        }
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    std::sort(r.lights.begin(), r.lights.end());
    r.lights.erase(std::unique(r.lights.begin(), r.lights.end()), r.lights.end());
    return r;
}

namespace {

/// "single-scattered light of point light 1 at (0, 0, 2), intensity 5": the type and each
/// parameter by its meaning, a direction or position as a point, a power as rgbText.
std::string lightMeaning(const LightSpec& light, const std::string& number) {
    return std::visit(
        [&](const auto& l) {
            std::string text = fmt::format("single-scattered light of {} light {}", l.kType, number);
            const char* sep = " ";
            for (const auto& param : l.params()) {
                const Vec3& v = l.*param.member;
                text += param.kind == LightParamKind::Power
                            ? fmt::format("{}{} {}", sep, param.meaning, rgbText(v))
                            : fmt::format("{}{} ({:g}, {:g}, {:g})", sep, param.meaning, v.x, v.y, v.z);
                sep = ", ";
            }
            return text;
        },
        light);
}

}  // namespace

std::vector<std::pair<std::string, std::string>> layerMeanings(const LayerRequest& request, const Scene& scene) {
    std::vector<std::pair<std::string, std::string>> out;
    for (const std::string& name : request.names()) {
        std::string meaning;
        const auto term = std::find_if(std::begin(kTermLayers), std::end(kTermLayers),
                                       [&](const TermLayer& t) { return name == t.name; });
        if (term != std::end(kTermLayers)) {
            meaning = term->meaning;
        } else {
            meaning = lightMeaning(scene.lights[std::size_t(std::stoul(name.substr(5)))], name.substr(5));
        }
        out.emplace_back(name, meaning);
    }
    return out;
}

}  // namespace vdbmarch
