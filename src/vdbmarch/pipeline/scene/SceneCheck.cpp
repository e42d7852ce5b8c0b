/// @file SceneCheck.cpp
/// Range checks of scene.md and name suggestions, for the scene file and the flags alike.
#include "vdbmarch/pipeline/scene/SceneCheck.h"

#include "vdbmarch/engine/film/Camera.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>

#include <fmt/format.h>

#include "vdbmarch/core/ClosestName.h"
#include "vdbmarch/core/Error.h"

namespace vdbmarch::scenecheck {
namespace {

bool isFinite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

/// Unit vector that survives huge or tiny components (scaling first avoids overflow).
Vec3 unit(const Vec3& v) {
    const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    return normalize(v / m);
}

/// Names a field as its source spells it: "medium.g = 1.5" in a file, "--g 1.5" as a flag.
struct Site {
    std::string prefix;  ///< "scene.json: " for a file, empty for flags
    bool flags = false;

    std::string value(double v) const { return fmt::format("{}", v); }
    std::string value(const Vec3& v) const {
        return fmt::format(flags ? "{},{},{}" : "[{}, {}, {}]", v.x, v.y, v.z);
    }
    std::string subject(const std::string& path, const std::string& flag, const std::string& value) const {
        return flags ? fmt::format("{} {}", flag, value) : fmt::format("{}{} = {}", prefix, path, value);
    }
};

void checkNumber(const Site& s, double v, const Range& r, const std::string& path, const std::string& flag) {
    if (!r.contains(v))
        throw usageError(fmt::format("{} is out of range {}", s.subject(path, flag, s.value(v)), r.text()));
}

void checkRgb(const Site& s, const Rgb& v, const std::string& path, const std::string& flag) {
    for (int i = 0; i < 3; ++i)
        if (!kNonNegative.contains(v[i]))
            throw usageError(fmt::format("{} is out of range {}", s.subject(path, flag, s.value(v)),
                                         kNonNegative.text()));
}

void checkDirection(const Site& s, const Vec3& v, const std::string& path, const std::string& flag) {
    if (!isFinite(v) || v == Vec3(0))
        throw usageError(fmt::format("{} must be non-zero and finite", s.subject(path, flag, s.value(v))));
}

/// Finite and within ±kMaxCoordinate, so that distances between camera points stay finite.
void checkPoint(const Site& s, const std::optional<Vec3>& p, const std::string& path, const std::string& flag) {
    if (!p) return;
    if (!isFinite(*p)) throw usageError(fmt::format("{} must be finite", s.subject(path, flag, s.value(*p))));
    if (std::max({std::abs(p->x), std::abs(p->y), std::abs(p->z)}) > kMaxCoordinate)
        throw usageError(fmt::format("{} is too far out: coordinates must be within +-{:g} world units",
                                     s.subject(path, flag, s.value(*p)), kMaxCoordinate));
}

/// A path or name that reaches the file system and the messages: no NUL, bounded length.
void checkText(const Site& s, const std::string& text, std::size_t maxBytes, const std::string& path,
               const std::string& flag) {
    if (text.find('\0') != std::string::npos)
        throw usageError(fmt::format("{} contains a NUL character", s.subject(path, flag, '"' + printable(text) + '"')));
    if (text.size() > maxBytes)
        throw usageError(fmt::format("{} is {} bytes long, over the limit of {}",
                                     s.subject(path, flag, '"' + printable(text, 40) + '"'), text.size(), maxBytes));
}

/// model.md §8's grids and constants.
void checkGrids(const Site& s, const Scene& sc) {
    for (const GridRoleSpec& role : kGridRoles)
        checkText(s, sc.roleGrids[role.role], role.channels ? 3 * kMaxGridNameBytes + 2 : kMaxGridNameBytes,
                  std::string("medium.") + role.key, role.flag);
    checkNumber(s, sc.medium.emission_scale, kNonNegative, "medium.emission_scale", "--emission-scale");
    checkRgb(s, sc.medium.emission_color, "medium.emission_color", "--emission-color");
    checkNumber(s, sc.medium.temperature_scale, kFinite, "medium.temperature_scale", "--temperature-scale");
    checkNumber(s, sc.medium.temperature_offset, kFinite, "medium.temperature_offset", "--temperature-offset");
    if (const GridRoleSpec* r = unmetNeed(sc.roleGrids)) {
        const GridRoleSpec& needed = gridRoleSpec(r->needs);
        throw usageError(fmt::format("{} needs an {} ({}): {}",
                                     s.subject(std::string("medium.") + r->key, r->flag,
                                               '"' + printable(sc.roleGrids[r->role]) + '"'),
                                     needed.what, s.flags ? needed.flag : std::string("medium.") + needed.key,
                                     r->why));
    }
    for (const GridRoleSpec& role : kGridRoles) {
        const std::string& c = sc.roleGrids[role.role];
        if (!role.channels || c.empty()) continue;
        const auto commas = std::count(c.begin(), c.end(), ',');
        const bool emptyName = c.find(",,") != std::string::npos || (commas > 0 && (c.front() == ',' || c.back() == ','));
        if ((commas != 0 && commas != 2) || emptyName)
            throw usageError(fmt::format("{} must name one vec3 grid or three scalar grids as R,G,B",
                                         s.subject(std::string("medium.") + role.key, role.flag,
                                                   '"' + printable(c) + '"')));
    }
}

/// Each parameter by its kind; the flags list each type's lights in their own flag
/// ("--light #2 direction", "--point-light #1 intensity").
void checkLight(const Site& s, const LightSpec& light, std::size_t index, std::size_t ofType) {
    std::visit(
        [&](const auto& l) {
            const std::string path = fmt::format("lights[{}].", index), flag = fmt::format("{} #{} ", l.kFlag, ofType);
            for (const auto& param : l.params()) {
                const Vec3& v = l.*param.member;
                switch (param.kind) {
                case LightParamKind::Direction: checkDirection(s, v, path + param.key, flag + "direction"); break;
                case LightParamKind::Position: checkPoint(s, v, path + param.key, flag + param.key); break;
                case LightParamKind::Power: checkRgb(s, v, path + param.key, flag + param.key); break;
                }
            }
        },
        light);
}

void checkCamera(const Site& s, const CameraSpec& c) {
    checkPoint(s, c.eye, "camera.eye", "--eye");
    checkPoint(s, c.lookat, "camera.lookat", "--lookat");
    checkDirection(s, c.up, "camera.up", "--up");
    checkNumber(s, c.fov, kFov, "camera.fov", "--fov");
    if (c.fov < kMinFov)
        throw usageError(fmt::format("{} is below the smallest field of view, {:g} degrees",
                                     s.subject("camera.fov", "--fov", s.value(c.fov)), kMinFov));
    checkNumber(s, c.width, kResolution, "camera.width", "--res width");
    checkNumber(s, c.height, kResolution, "camera.height", "--res height");

    // model.md §4: the default eye sits on the view axis of the medium's centre (+z, or −y
    // for a Z-up `up`) and the default lookat is that centre, so the view direction is
    // known here only when both or neither are given; otherwise it depends on the medium
    // and Camera checks it once that is loaded.
    std::optional<Vec3> view;
    if (c.eye && c.lookat) {
        if (*c.eye == *c.lookat)
            throw usageError(fmt::format("{} equals the lookat point, so the camera has no view direction",
                                         s.subject("camera.eye", "--eye", s.value(*c.eye))));
        view = *c.lookat - *c.eye;
    } else if (!c.eye && !c.lookat) {
        view = -defaultViewAxis(c.up);
    }
    if (view && length(cross(unit(c.up), unit(*view))) < 1e-6)
        throw usageError(fmt::format("{} is parallel to the view direction {}",
                                     s.subject("camera.up", "--up", s.value(c.up)), s.value(unit(*view))));
}

}  // namespace

std::string Range::text() const {
    return fmt::format("{}{}, {}{}", loOpen ? '(' : '[', lo, hi, hiOpen ? ')' : ']');
}

std::string printable(std::string s, std::size_t maxChars) {
    if (s.size() > maxChars) {
        std::size_t n = maxChars;
        while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;  // whole UTF-8 characters
        s = s.substr(0, n) + "...";
    }
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 0x20) c = '?';
    return s;
}

void checkScene(const Scene& sc, const std::string& prefix, bool flags) {
    const Site s{prefix, flags};
    checkText(s, sc.vdb, kMaxPathBytes, "vdb", "input");
    checkText(s, sc.grid, kMaxGridNameBytes, "grid", "--grid");
    checkCamera(s, sc.camera);
    checkRgb(s, sc.medium.sigma_a, "medium.sigma_a", "--sigma-a");
    checkRgb(s, sc.medium.sigma_s, "medium.sigma_s", "--sigma-s");
    checkNumber(s, sc.medium.g, kG, "medium.g", "--g");
    checkNumber(s, sc.medium.density_scale, kNonNegative, "medium.density_scale", "--density-scale");
    checkGrids(s, sc);
    if (sc.lights.size() > kMaxLights)
        throw usageError(fmt::format("{}{} lights are over the limit of {}", flags ? "" : prefix, sc.lights.size(),
                                     kMaxLights));
    std::array<std::size_t, kLightTypeCount> ofType{};  // flags number each type's lights apart
    for (size_t i = 0; i < sc.lights.size(); ++i) checkLight(s, sc.lights[i], i, ++ofType[sc.lights[i].index()]);
    checkRgb(s, sc.background, "background", "--background");
    checkNumber(s, sc.render.step, kPositive, "render.step", "--step");
    checkNumber(s, sc.render.shadow_step, kPositive, "render.shadow_step", "--shadow-step");
    checkNumber(s, sc.render.spp, kSpp, "render.spp", "--spp");
    checkNumber(s, sc.render.min_transmittance, kMinTransmittance, "render.min_transmittance", "--min-transmittance");
}

}  // namespace vdbmarch::scenecheck
