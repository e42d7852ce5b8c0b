#pragma once
// One rule for every flag: a value given empty (`--layers ''`, `--grid=`, an input of '')
// is a usage error naming the flag, never a silent default or "none". A flag left out
// takes its default; environment variables set to "" count as unset (docs/cli.md).
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace vdbmarch::cli {

/// @brief Throws usageError naming the first option of `command` given with an empty value.
void refuseEmptyValues(const CLI::App& command);

/// @brief argv for CLI::App::parse (reversed, without the program name), each `--name=`
/// of an option of `app` that takes a value, before a `--`, given as `--name` and an empty
/// value, so that it meets the rule above instead of CLI11's "1 required TEXT missing".
std::vector<std::string> argumentsToParse(int argc, char** argv, const CLI::App& app);

}  // namespace vdbmarch::cli
