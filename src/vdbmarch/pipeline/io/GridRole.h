#pragma once
/// @file GridRole.h
/// What a grid holds for a render, and the roles a render names beside the density
/// (model.md §8) as one list: the scene file's keys, the flags, the checks and the
/// loader's picks go over it, so a new role (a velocity grid) is one more entry here and
/// its meaning where the engine reads it.
#include <algorithm>
#include <array>
#include <cstddef>
#include <string>

namespace vdbmarch {

/// Every role a grid can have; io/openvdb/GridRoles.h guesses one from a grid's name.
enum class GridRole { None, Density, Emission, Temperature, Color, Velocity };

struct GridRoleSpec {
    GridRole role;
    const char* key;   ///< medium.<key> in a scene file
    const char* flag;  ///< the render flag naming it
    const char* what;  ///< in messages: "no grid named 'x' for the <what>"
    bool channels;     ///< one vec3 grid or three scalar grids "R,G,B" (else one scalar grid)
    /// The role it is meaningless without (None: none), and why, for the error.
    GridRole needs;
    const char* why;
};

/// The roles a render may name a grid for, beside the density (`grid`).
inline constexpr std::array<GridRoleSpec, 3> kGridRoles{{
    {GridRole::Emission, "emission_grid", "--emission-grid", "emission grid", false, GridRole::None, ""},
    {GridRole::Temperature, "temperature_grid", "--temperature-grid", "temperature grid", false, GridRole::Emission,
     "the temperature gives the emission its colour"},
    {GridRole::Color, "color_grid", "--color-grid", "colour grid", true, GridRole::None, ""},
}};
inline constexpr std::size_t kGridRoleCount = kGridRoles.size();

/// @brief The role's place in kGridRoles (kGridRoleCount for one not there: None, Density).
constexpr std::size_t roleIndex(GridRole role) {
    std::size_t i = 0;
    while (i < kGridRoleCount && kGridRoles[i].role != role) ++i;
    return i;
}

/// @brief The entry of a role of kGridRoles.
inline const GridRoleSpec& gridRoleSpec(GridRole role) { return kGridRoles.at(roleIndex(role)); }

/// The grid each role names, picked like `grid` (`name` or `name[N]`); "" = none.
struct ExtraGridNames {
    std::array<std::string, kGridRoleCount> names;

    std::string& operator[](GridRole role) { return names.at(roleIndex(role)); }
    const std::string& operator[](GridRole role) const { return names.at(roleIndex(role)); }
    bool any() const {
        return std::any_of(names.begin(), names.end(), [](const std::string& n) { return !n.empty(); });
    }
};

/// @brief The first role named without the role it needs, or null.
inline const GridRoleSpec* unmetNeed(const ExtraGridNames& names) {
    for (const GridRoleSpec& r : kGridRoles)
        if (r.needs != GridRole::None && !names[r.role].empty() && names[r.needs].empty()) return &r;
    return nullptr;
}

}  // namespace vdbmarch
