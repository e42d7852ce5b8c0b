/// @file SceneJson.cpp
/// Scene file parsing and writing (scene.md); the ranges live in SceneCheck.
#include "vdbmarch/pipeline/scene/SceneJson.h"

#include "vdbmarch/pipeline/io/GuardedFile.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/scene/SceneCheck.h"
#include "vdbmarch/pipeline/sequence/FrameList.h"

namespace vdbmarch {
namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;
using namespace scenecheck;

/// The value as written, shortened so that a misplaced object cannot flood the message.
std::string brief(const json& v) {
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
    return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

std::string joinPath(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
}

// ---- JSON reading: types here, ranges in checkScene

/// Reads JSON values into Scene fields; each failure names the field's path and value.
class Reader {
public:
    explicit Reader(std::string prefix) : mPrefix(std::move(prefix)) {}

    [[noreturn]] void fail(const std::string& path, const json& v, const std::string& what) const {
        throw usageError(fmt::format("{}{} = {} {}", mPrefix, path, brief(v), what));
    }

    /// Rejects a non-object and any unknown key, suggesting the closest known one.
    void object(const json& j, const std::string& path, const std::vector<std::string>& known) const {
        if (!j.is_object()) fail(path, j, "must be an object");
        for (const auto& item : j.items())
            if (std::find(known.begin(), known.end(), item.key()) == known.end())
                throw usageError(fmt::format("{}unknown field '{}' (did you mean '{}'?)", mPrefix,
                                             printable(joinPath(path, item.key())), closestName(item.key(), known)));
    }

    double number(const json& j, const std::string& path) const {
        if (!j.is_number()) fail(path, j, "must be a number");
        return j.get<double>();
    }

    Vec3 vec3(const json& j, const std::string& path) const {
        const bool ok = j.is_array() && j.size() == 3 &&
                        std::all_of(j.begin(), j.end(), [](const json& e) { return e.is_number(); });
        if (!ok) fail(path, j, "must be an array of 3 numbers");
        return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
    }

    Rgb rgb(const json& j, const std::string& path) const {
        if (j.is_number()) return Rgb(j.get<double>());
        if (!j.is_array()) fail(path, j, "must be a number or an array of 3 numbers");
        return vec3(j, path);
    }

    /// Range-checked here, before the cast, so that 1e10 cannot wrap around.
    long long integer(const json& j, const std::string& path, const Range& r) const {
        if (!j.is_number()) fail(path, j, "must be an integer");
        const double v = j.get<double>();  // exact far beyond any range used here
        if (j.is_number_float() && v != std::floor(v)) fail(path, j, "must be an integer");
        if (!r.contains(v)) fail(path, j, "is out of range " + r.text());
        return static_cast<long long>(v);
    }

    bool boolean(const json& j, const std::string& path) const {
        if (!j.is_boolean()) fail(path, j, "must be true or false");
        return j.get<bool>();
    }

    /// Never empty: as with the flags, "" is refused rather than read as "none" or the
    /// default; a field left out takes its default.
    std::string string(const json& j, const std::string& path) const {
        if (!j.is_string()) fail(path, j, "must be a string");
        if (j.get_ref<const std::string&>().empty()) fail(path, j, "is empty; leave the field out for its default");
        return j.get<std::string>();
    }

    const std::string& prefix() const { return mPrefix; }

private:
    std::string mPrefix;
};

const json* field(const json& j, const char* key) {
    const auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
}

/// dir/path for a relative path; "." parts are dropped but ".." is kept, since collapsing
/// it would be wrong when the folder is a symbolic link.
std::string resolveAgainst(const std::string& path, const std::string& dir) {
    if (fs::path(path).is_absolute() || dir.empty()) return path;
    fs::path out;
    for (const fs::path& part : fs::path(dir) / path)
        if (part != ".") out /= part;
    return out.string();
}

void readCamera(const Reader& r, const json& j, CameraSpec& c) {
    r.object(j, "camera", {"eye", "lookat", "up", "fov", "width", "height"});
    if (auto v = field(j, "eye")) c.eye = r.vec3(*v, "camera.eye");
    if (auto v = field(j, "lookat")) c.lookat = r.vec3(*v, "camera.lookat");
    if (auto v = field(j, "up")) c.up = r.vec3(*v, "camera.up");
    if (auto v = field(j, "fov")) c.fov = r.number(*v, "camera.fov");
    if (auto v = field(j, "width")) c.width = static_cast<int>(r.integer(*v, "camera.width", kResolution));
    if (auto v = field(j, "height")) c.height = static_cast<int>(r.integer(*v, "camera.height", kResolution));
}

void readMedium(const Reader& r, const json& j, Scene& s) {
    std::vector<std::string> known = {"sigma_a",        "sigma_s",           "g",
                                      "density_scale",  "levelset",          "emission_scale",
                                      "emission_color", "temperature_scale", "temperature_offset",
                                      "blackbody_mode"};
    for (const GridRoleSpec& role : kGridRoles) known.emplace_back(role.key);
    r.object(j, "medium", known);
    for (const GridRoleSpec& role : kGridRoles)
        if (auto v = field(j, role.key)) s.roleGrids[role.role] = r.string(*v, std::string("medium.") + role.key);
    MediumSpec& m = s.medium;
    if (auto v = field(j, "sigma_a")) m.sigma_a = r.rgb(*v, "medium.sigma_a");
    if (auto v = field(j, "sigma_s")) m.sigma_s = r.rgb(*v, "medium.sigma_s");
    if (auto v = field(j, "g")) m.g = r.number(*v, "medium.g");
    if (auto v = field(j, "density_scale")) m.density_scale = r.number(*v, "medium.density_scale");
    if (auto v = field(j, "levelset"))
        s.levelset = parseLevelSetMode(r.string(*v, "medium.levelset"), r.prefix() + "medium.levelset");
    if (auto v = field(j, "emission_scale")) m.emission_scale = r.number(*v, "medium.emission_scale");
    if (auto v = field(j, "emission_color")) m.emission_color = r.rgb(*v, "medium.emission_color");
    if (auto v = field(j, "temperature_scale")) m.temperature_scale = r.number(*v, "medium.temperature_scale");
    if (auto v = field(j, "temperature_offset")) m.temperature_offset = r.number(*v, "medium.temperature_offset");
    if (auto v = field(j, "blackbody_mode"))
        m.blackbody_mode = parseBlackbodyMode(r.string(*v, "medium.blackbody_mode"), r.prefix() + "medium.blackbody_mode");
}

/// " (did you mean 'point'?)" for a near miss of a light type ("Point", "spot"), else "".
std::string closeLightType(const std::string& type) {
    std::string lower = type;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const std::string close = closeName(lower, lightTypes());
    return close.empty() ? "" : " (did you mean '" + close + "'?)";
}

/// A light's fields are its type's parameters (engine/light/), each read as a vector or an
/// rgb by its kind; a required one left out is refused.
template <class Spec>
void readLightParams(const Reader& r, const json& e, const std::string& path, Spec& l) {
    std::vector<std::string> known{"type"};
    for (const auto& param : Spec::params()) known.emplace_back(param.key);
    r.object(e, path, known);
    for (const auto& param : Spec::params()) {
        const std::string at = path + "." + param.key;
        const json* v = field(e, param.key);
        if (!v && param.required)
            r.fail(path, e, fmt::format("is a {} light without '{}'", Spec::kType, param.key));
        if (v) l.*param.member = param.kind == LightParamKind::Power ? r.rgb(*v, at) : r.vec3(*v, at);
    }
}

/// An empty list is accepted: it is explicit intent (e.g. an alpha or transmittance-only
/// render) and simply leaves only the background, which is not an error.
void readLights(const Reader& r, const json& j, std::vector<LightSpec>& lights) {
    if (!j.is_array()) r.fail("lights", j, "must be an array of lights");
    lights.clear();
    for (size_t i = 0; i < j.size(); ++i) {
        const std::string path = fmt::format("lights[{}]", i);
        const json& e = j[i];
        std::optional<LightSpec> l = LightSpec{};
        if (!e.is_object()) r.fail(path, e, "must be an object");
        if (auto v = field(e, "type")) {
            // The type decides which fields are known: "Point" must not read as a
            // directional light with an unknown 'intensity'.
            const std::string type = r.string(*v, path + ".type");
            l = defaultLightOfType(type);
            if (!l)
                throw usageError(fmt::format("{}{}.type '{}' is not a light type: {}{}", r.prefix(), path,
                                             printable(type), fmt::join(lightTypes(), " or "),
                                             closeLightType(type)));
        }
        std::visit([&](auto& spec) { readLightParams(r, e, path, spec); }, *l);
        lights.push_back(*l);
    }
}

void readRender(const Reader& r, const json& j, RenderSpec& rs) {
    r.object(j, "render", {"step", "shadow_step", "spp", "seed", "traversal", "interpolation", "min_transmittance",
                          "shadow_estimator", "light_cache"});
    if (auto v = field(j, "step")) rs.step = r.number(*v, "render.step");
    if (auto v = field(j, "shadow_step")) rs.shadow_step = r.number(*v, "render.shadow_step");
    if (auto v = field(j, "spp")) rs.spp = static_cast<int>(r.integer(*v, "render.spp", kSpp));
    if (auto v = field(j, "seed")) rs.seed = static_cast<std::uint32_t>(r.integer(*v, "render.seed", kSeed));
    if (auto v = field(j, "traversal"))
        rs.traversal = parseTraversal(r.string(*v, "render.traversal"), r.prefix() + "render.traversal");
    if (auto v = field(j, "interpolation"))
        rs.interpolation =
            parseInterpolation(r.string(*v, "render.interpolation"), r.prefix() + "render.interpolation");
    if (auto v = field(j, "shadow_estimator"))
        rs.shadow_estimator =
            parseShadowEstimator(r.string(*v, "render.shadow_estimator"), r.prefix() + "render.shadow_estimator");
    if (auto v = field(j, "min_transmittance")) rs.min_transmittance = r.number(*v, "render.min_transmittance");
    if (auto v = field(j, "light_cache")) {
        // true / false: scenes and headers written before the modes existed.
        if (v->is_boolean())
            rs.light_cache = v->get<bool>() ? LightCacheMode::On : LightCacheMode::Off;
        else
            rs.light_cache =
                parseLightCacheMode(r.string(*v, "render.light_cache"), r.prefix() + "render.light_cache");
    }
}

/// nlohmann silently keeps the last of repeated keys; a repeated field is a mistake to report.
/// Parser errors become one line with the source name, line and column.
json parseStrict(const std::string& text, const std::string& prefix) {
    std::vector<std::set<std::string>> seen;
    // Checked as each container opens, so that 100,000 nested '[' are refused before the
    // recursive dump() of an error message (or the destructor) can overflow the stack.
    auto onEvent = [&](int depth, json::parse_event_t event, json& parsed) {
        if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
            depth >= kMaxSceneDepth)
            throw usageError(fmt::format("{}invalid JSON: nested deeper than {} levels", prefix, kMaxSceneDepth));
        if (event == json::parse_event_t::object_start) seen.emplace_back();
        if (event == json::parse_event_t::object_end) seen.pop_back();
        if (event == json::parse_event_t::key && !seen.back().insert(parsed.get<std::string>()).second)
            throw usageError(fmt::format("{}duplicate field '{}'", prefix, printable(parsed.get<std::string>())));
        return true;
    };
    try {
        return json::parse(text, onEvent);
    } catch (const json::parse_error& e) {
        const std::string what = e.what();
        const size_t at = what.find("line ");
        throw usageError(fmt::format("{}invalid JSON at {}", prefix,
                                     printable(at == std::string::npos ? what : what.substr(at))));
    } catch (const json::exception& e) {  // e.g. "number overflow parsing '1e400'"
        const std::string what = e.what();
        const size_t at = what.find("] ");
        throw usageError(fmt::format("{}invalid JSON: {}", prefix,
                                     printable(at == std::string::npos ? what : what.substr(at + 2))));
    }
}

size_t pickName(const std::string& text, const std::string& what, const std::vector<std::string>& names) {
    const auto it = std::find(names.begin(), names.end(), text);
    if (it != names.end()) return static_cast<size_t>(it - names.begin());
    throw usageError(fmt::format("{} '{}' is not one of: {} (did you mean '{}'?)", what, printable(text),
                                 fmt::join(names, ", "), closestName(text, names)));
}

using ojson = nlohmann::ordered_json;  // keeps scene.md's field order for diffs

ojson array3(const Vec3& v) { return ojson::array({v.x, v.y, v.z}); }

/// scene.md's layout: one field (or light) per line, so that a diff of two resolved scenes
/// shows one line per changed value; nlohmann's dump(2) puts every number on its own line.
void write(const ojson& j, const std::string& indent, bool inlined, std::string& out) {
    if (j.is_object() && !inlined) {
        out += "{";
        const char* sep = "\n";
        for (const auto& item : j.items()) {
            out += sep + indent + "  " + ojson(item.key()).dump() + ": ";
            write(item.value(), indent + "  ", false, out);
            sep = ",\n";
        }
        out += "\n" + indent + "}";
    } else if (j.is_array() && !inlined && !j.empty() && j[0].is_object()) {  // lights: one a line
        out += "[";
        const char* sep = "\n";
        for (const ojson& e : j) {
            out += sep + indent + "  ";
            write(e, indent + "  ", true, out);
            sep = ",\n";
        }
        out += "\n" + indent + "]";
    } else if (j.is_structured()) {
        out += j.is_object() ? "{ " : "[";
        const char* sep = "";
        for (const auto& item : j.items()) {
            out += sep;
            if (j.is_object()) out += ojson(item.key()).dump() + ": ";
            write(item.value(), indent, true, out);
            sep = ", ";
        }
        out += j.is_object() ? " }" : "]";
    } else {
        out += j.dump(-1, ' ', false, ojson::error_handler_t::replace);
    }
}

}  // namespace

// Name order must follow the enum order.
Traversal parseTraversal(const std::string& text, const std::string& what) {
    return static_cast<Traversal>(pickName(text, what, {"auto", "hdda", "dda"}));
}

Interpolation parseInterpolation(const std::string& text, const std::string& what) {
    return static_cast<Interpolation>(pickName(text, what, {"trilinear", "nearest"}));
}

ShadowEstimator parseShadowEstimator(const std::string& text, const std::string& what) {
    return static_cast<ShadowEstimator>(pickName(text, what, {"exact", "lattice"}));
}

LightCacheMode parseLightCacheMode(const std::string& text, const std::string& what) {
    return static_cast<LightCacheMode>(pickName(text, what, {"auto", "on", "off"}));
}

BlackbodyMode parseBlackbodyMode(const std::string& text, const std::string& what) {
    return static_cast<BlackbodyMode>(pickName(text, what, {"normalized", "physical"}));
}

Scene sceneFromJson(const std::string& text, const std::string& sceneDir, const std::string& sourceName) {
    const std::string prefix = sourceName.empty() ? "" : sourceName + ": ";
    const json j = parseStrict(text, prefix);
    if (!j.is_object())
        throw usageError(fmt::format("{}a scene must be a JSON object, not {}", prefix, brief(j)));
    const Reader r(prefix);
    r.object(j, "", {"vdb", "frames", "grid", "camera", "medium", "lights", "background", "render"});

    Scene s;
    if (auto v = field(j, "vdb")) {
        s.vdb = r.string(*v, "vdb");
        if (s.vdb.empty()) r.fail("vdb", *v, "must be a path");
        s.vdb = resolveAgainst(s.vdb, sceneDir);
    }
    if (auto v = field(j, "frames")) {
        s.frames = r.string(*v, "frames");
        parseFrameList(s.frames, prefix + "frames");  // checked here, so the error names the file
    }
    if (auto v = field(j, "grid")) s.grid = r.string(*v, "grid");
    if (auto v = field(j, "camera")) readCamera(r, *v, s.camera);
    if (auto v = field(j, "medium")) readMedium(r, *v, s);
    if (auto v = field(j, "lights")) readLights(r, *v, s.lights);
    if (auto v = field(j, "background")) s.background = r.rgb(*v, "background");
    if (auto v = field(j, "render")) readRender(r, *v, s.render);

    checkScene(s, prefix, false);
    for (LightSpec& l : s.lights) normalizeLightDirs(l);  // after the zero check
    return s;
}

Scene loadSceneFile(const std::string& path) {
    // Through the guard: a FIFO, a device or a folder is refused, never read for ever.
    GuardedInput file(path);
    std::string text;
    if (!file.ok() || !file.readAll(kMaxSceneFileBytes, text))
        throw usageError(guardMessage("scene file", path, file.problem()));
    // JSON has no NUL byte; a parser that stopped there would take a prefix for the file.
    if (const std::size_t nul = text.find('\0'); nul != std::string::npos)
        throw usageError(fmt::format("scene file '{}': a NUL byte at offset {}; it is not a JSON text file",
                                     shownPath(path), nul));
    // An absolute folder, so that the resolved `vdb` is absolute (scene.md: EXR header).
    std::error_code ec;
    const fs::path abs = fs::absolute(path, ec);
    return sceneFromJson(text, (ec ? fs::path(path) : abs).parent_path().string(), printable(path));
}

std::string sceneToJson(const Scene& s) {
    ojson j = ojson::object();
    if (!s.vdb.empty()) j["vdb"] = s.vdb;
    if (!s.frames.empty()) j["frames"] = s.frames;
    if (!s.grid.empty()) j["grid"] = s.grid;
    // Built apart and then moved in: ordered_json's storage is a vector, so references
    // into `j` would dangle on the next insertion.
    ojson cam = ojson::object();
    if (s.camera.eye) cam["eye"] = array3(*s.camera.eye);
    if (s.camera.lookat) cam["lookat"] = array3(*s.camera.lookat);
    cam["up"] = array3(s.camera.up);
    cam["fov"] = s.camera.fov;
    cam["width"] = s.camera.width;
    cam["height"] = s.camera.height;
    j["camera"] = std::move(cam);
    j["medium"] = {{"sigma_a", array3(s.medium.sigma_a)},
                   {"sigma_s", array3(s.medium.sigma_s)},
                   {"g", s.medium.g},
                   {"density_scale", s.medium.density_scale}};
    ojson lights = ojson::array();
    for (const LightSpec& light : s.lights)
        std::visit(
            [&](const auto& l) {
                ojson o = {{"type", l.kType}};
                for (const auto& param : l.params()) o[param.key] = array3(l.*param.member);
                lights.push_back(std::move(o));
            },
            light);
    j["lights"] = std::move(lights);
    j["background"] = array3(s.background);
    j["render"] = {{"step", s.render.step},
                   {"shadow_step", s.render.shadow_step},
                   {"shadow_estimator", toString(s.render.shadow_estimator)},
                   {"spp", s.render.spp},
                   {"seed", s.render.seed},
                   {"traversal", toString(s.render.traversal)},
                   {"interpolation", toString(s.render.interpolation)},
                   {"min_transmittance", s.render.min_transmittance}};
    // An option beyond scene.md: written unless off, so headers of renders without it
    // match scene.md.
    if (s.render.light_cache != LightCacheMode::Off) j["render"]["light_cache"] = toString(s.render.light_cache);
    if (s.levelset != LevelSetMode::Refuse) j["medium"]["levelset"] = toString(s.levelset);
    // model.md §8's fields, written with the grids that use them, so that the headers of
    // renders without them stay as they were.
    ojson& m = j["medium"];
    const std::string &emission = s.roleGrids[GridRole::Emission], &temperature = s.roleGrids[GridRole::Temperature],
                      &color = s.roleGrids[GridRole::Color];
    if (!emission.empty()) {
        m["emission_grid"] = emission;
        m["emission_scale"] = s.medium.emission_scale;
        if (temperature.empty()) m["emission_color"] = array3(s.medium.emission_color);
    }
    if (!temperature.empty()) {
        m["temperature_grid"] = temperature;
        m["temperature_scale"] = s.medium.temperature_scale;
        m["temperature_offset"] = s.medium.temperature_offset;
        m["blackbody_mode"] = toString(s.medium.blackbody_mode);
    }
    if (!color.empty()) m["color_grid"] = color;
    std::string out;
    write(j, "", false, out);
    return out + "\n";
}

void validateScene(const Scene& s) { checkScene(s, "", true); }

}  // namespace vdbmarch
