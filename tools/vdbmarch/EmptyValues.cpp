#include "EmptyValues.h"

#include <fmt/format.h>

#include "vdbmarch/core/Error.h"

namespace vdbmarch::cli {

void refuseEmptyValues(const CLI::App& command) {
    for (const CLI::Option* option : command.get_options()) {
        // Switches (--half, -v) take no value: CLI11 records "true" for them.
        if (option->count() == 0 || option->get_expected_min() == 0) continue;
        for (const std::string& value : option->results()) {
            if (!value.empty()) continue;
            if (!option->nonpositional()) throw usageError(option->get_name() + ": an empty value");
            // -o and the like have no default to fall back to (render's -o is checked after
            // parsing, as --list-displays needs none: its help says "(required)").
            const bool required =
                option->get_required() || option->get_description().find("(required)") != std::string::npos;
            throw usageError(option->get_name(false, true) + ": an empty value; give one" +
                             (required ? "" : ", or leave the flag out for its default"));
        }
    }
}

namespace {

/// Whether `name` ("--layers") is an option of `app` or of one of its subcommands that
/// takes a value (a switch given as `--half=` is left to CLI11, which names it).
bool takesValue(const CLI::App& app, const std::string& name) {
    if (const CLI::Option* o = app.get_option_no_throw(name); o && o->get_expected_min() > 0) return true;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        if (takesValue(*sub, name)) return true;
    return false;
}

}  // namespace

std::vector<std::string> argumentsToParse(int argc, char** argv, const CLI::App& app) {
    std::vector<std::string> args;
    bool rest = false;  // after "--": another command's arguments, passed on as they are
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        rest = rest || a == "--";
        if (!rest && a.size() > 3 && a.compare(0, 2, "--") == 0 && a.find('=') == a.size() - 1 &&
            takesValue(app, a.substr(0, a.size() - 1))) {
            args.push_back(a.substr(0, a.size() - 1));
            args.emplace_back();
        } else {
            args.push_back(a);
        }
    }
    return {args.rbegin(), args.rend()};
}

}  // namespace vdbmarch::cli
