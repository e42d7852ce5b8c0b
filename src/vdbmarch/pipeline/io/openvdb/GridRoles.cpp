#include "vdbmarch/pipeline/io/openvdb/GridRoles.h"

#include <algorithm>
#include <cctype>

namespace vdbmarch {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

bool oneOf(const std::string& name, std::initializer_list<const char*> names) {
    return std::any_of(names.begin(), names.end(), [&](const char* n) { return name == n; });
}

bool isVector(const GridEntry& g) { return g.valueType == "vec3s" || g.valueType == "vec3d"; }

/// A scalar channel of a colour written as three grids: color_r, colour.g, cd_b, …
bool isColorChannel(const std::string& n) {
    if (n.size() < 3) return false;
    const std::string stem = n.substr(0, n.size() - 2);
    const char sep = n[n.size() - 2], c = n.back();
    return (sep == '_' || sep == '.') && (c == 'r' || c == 'g' || c == 'b') && oneOf(stem, {"color", "colour", "cd", "col"});
}

}  // namespace

GridRole likelyRole(const GridEntry& g) {
    const std::string n = lower(g.name);
    if (isVector(g)) {
        if (oneOf(n, {"cd", "color", "colour", "col", "albedo"})) return GridRole::Color;
        if (oneOf(n, {"vel", "v", "velocity", "velocities"})) return GridRole::Velocity;
        return GridRole::None;
    }
    if (!g.isScalar()) return GridRole::None;
    if (oneOf(n, {"density", "smoke", "soot", "dens", "fog"})) return GridRole::Density;
    if (oneOf(n, {"flame", "flames", "fire", "emission", "emit", "emissive", "burn"})) return GridRole::Emission;
    if (oneOf(n, {"temperature", "temp", "heat"})) return GridRole::Temperature;
    if (isColorChannel(n)) return GridRole::Color;
    if (oneOf(n, {"vel.x", "vel.y", "vel.z", "vel_x", "vel_y", "vel_z", "velocity_x", "velocity_y", "velocity_z"}))
        return GridRole::Velocity;
    return GridRole::None;
}

const char* roleName(GridRole role) {
    switch (role) {
        case GridRole::Density: return "density";
        case GridRole::Emission: return "emission";
        case GridRole::Temperature: return "temperature";
        case GridRole::Color: return "colour";
        case GridRole::Velocity: return "velocity";
        case GridRole::None: break;
    }
    return "";
}

std::string fireFlags(const std::vector<GridEntry>& grids, const std::vector<bool>& empty) {
    auto usable = [&](std::size_t i) { return i >= empty.size() || !empty[i]; };
    auto first = [&](GridRole role, bool vector, std::initializer_list<const char*> prefer) -> std::string {
        for (const char* name : prefer)
            for (std::size_t i = 0; i < grids.size(); ++i)
                if (usable(i) && likelyRole(grids[i]) == role && isVector(grids[i]) == vector && lower(grids[i].name) == name)
                    return grids[i].label();
        for (std::size_t i = 0; i < grids.size(); ++i)
            if (usable(i) && likelyRole(grids[i]) == role && isVector(grids[i]) == vector &&
                !isColorChannel(lower(grids[i].name)))
                return grids[i].label();
        return "";
    };
    std::string flags;
    const std::string temperature = first(GridRole::Temperature, false, {"temperature", "temp", "heat"});
    std::string emission = first(GridRole::Emission, false, {"flame", "flames", "fire", "emission"});
    if (emission.empty()) emission = temperature;
    auto add = [&](GridRole role, const std::string& name) {
        if (!name.empty()) flags += (flags.empty() ? "" : " ") + std::string(gridRoleSpec(role).flag) + " " + name;
    };
    add(GridRole::Emission, emission);
    add(GridRole::Temperature, temperature);
    std::string color = first(GridRole::Color, true, {"cd", "color", "colour"});
    if (color.empty()) {
        // Three scalar grids of one stem, each present.
        for (const char* stem : {"color_", "colour_", "cd_", "color.", "colour.", "cd."}) {
            std::string names[3];
            for (std::size_t i = 0; i < grids.size(); ++i)
                for (int c = 0; c < 3; ++c)
                    if (names[c].empty() && usable(i) && grids[i].isScalar() &&
                        lower(grids[i].name) == std::string(stem) + "rgb"[c])
                        names[c] = grids[i].label();
            if (!names[0].empty() && !names[1].empty() && !names[2].empty()) {
                color = names[0] + "," + names[1] + "," + names[2];
                break;
            }
        }
    }
    add(GridRole::Color, color);
    return flags;
}

}  // namespace vdbmarch
