#pragma once
// The scene's flags (docs/scene.md): taken as text and parsed by the library, so their
// errors are worded like the scene file's.
#include <CLI/CLI.hpp>

#include <array>
#include <map>
#include <string>
#include <vector>

#include "vdbmarch/pipeline/scene/Scene.h"

namespace vdbmarch::cli {

class SceneFlagTable {
public:
    /// @brief Adds every scene flag to `render`.
    void add(CLI::App& render);
    /// @brief Overrides the fields of `scene` whose flags were given.
    void apply(const CLI::App& render, Scene& scene) const;
    /// @brief Only the medium's σ and density scale (for `info`'s optical depth).
    void addMedium(CLI::App& app);
    void applyMedium(const CLI::App& app, Scene& scene) const;

private:
    void addOne(CLI::App& app, const std::string& flag, const std::string& help) {
        app.add_option(flag, mValues[flag], help);
    }

    std::map<std::string, std::string> mValues;  // flag -> text, for the flags given
    std::array<std::vector<std::string>, kLightTypeCount> mLightFlags;  ///< per light type
};

}  // namespace vdbmarch::cli
