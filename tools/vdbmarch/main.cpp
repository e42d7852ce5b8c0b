// vdbmarch: the command line. A table of subcommands, each parsing its flags and calling
// the library (Subcommand.h); every error is one line on stderr (or a JSON event) and a
// documented exit code (kExitCodes).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "CliLog.h"
#include "EmptyValues.h"
#include "Subcommand.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/commands/Versions.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"

namespace {

using namespace vdbmarch;
using namespace vdbmarch::cli;

const char* kExitCodes =
    "Exit codes: 0 success, 1 other error, 2 usage error (bad flag, value or scene file),\n"
    "            3 input error (missing, unreadable, corrupt or unsuitable .vdb), 4 output error.";

/// `--log-format json` seen in argv, for errors CLI11 finds before the log exists.
bool asksJsonLog(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--log-format=json" || (a == "--log-format" && i + 1 < argc && std::string(argv[i + 1]) == "json"))
            return true;
    }
    return false;
}

int runMain(int argc, char** argv) {
    CLI::App app{"vdbmarch: physically based single-scattering renderer for OpenVDB fog volumes"};
    app.require_subcommand(1);
    app.set_version_flag("--version", versionLine());
    // Computed only when help is shown: loading the OCIO config costs every run otherwise.
    const auto footer = [] { return std::string(kExitCodes) + "\n" + versionLine() + "\nColour: " + describeDisplayConfig(); };
    app.footer(footer);
    const std::array<std::unique_ptr<Subcommand>, 4> table{makeRenderSubcommand(), makeInfoSubcommand(),
                                                           makeMergeSubcommand(), makeSubmitSubcommand()};
    for (const auto& command : table) command->add(app, footer);

    CliLog& log = CliLog::instance();
    try {
        app.name(argc > 0 && argv[0] ? argv[0] : "vdbmarch");
        std::vector<std::string> args = argumentsToParse(argc, argv, app);
        app.parse(args);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        // CLI11's own wording, in our one-line format, pointing to the help that applies.
        std::string help = "vdbmarch --help";
        for (const auto& command : table)
            if (command->app()->parsed()) help = fmt::format("vdbmarch {} --help", command->app()->get_name());
        if (asksJsonLog(argc, argv)) log.useJsonOnStderr();
        return log.fail(fmt::format("{} (see {})", singleLine(e.what(), 300), help), 2);
    }

    try {
        for (const auto& command : table)
            if (command->app()->parsed()) {
                try {
                    refuseEmptyValues(*command->app());
                } catch (const Error&) {
                    if (asksJsonLog(argc, argv)) log.useJsonOnStderr();
                    throw;
                }
                return command->run();
            }
        return 1;  // require_subcommand(1): not reached
    } catch (const Error& e) {
        return log.fail(e.what(), e.exitCode());
    } catch (const std::bad_alloc&) {
        return log.fail("out of memory (std::bad_alloc); lower --res, --spp or the volume's size", 1);
    } catch (const std::exception& e) {
        return log.fail(e.what(), 1);
    }
}

/// What the run printed on stdout (`info --json > f`, the render's paths) reached it: a
/// redirect that could not take it all (a full disk, a file-size limit) is an output
/// error, not a silent truncation behind exit 0.
int checkStdout(int code) {
    errno = 0;
    std::cout.flush();
    const bool lost = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
    if (!lost || code != 0) return code;
    return CliLog::instance().fail(
        fmt::format("cannot write the standard output{}", errno ? std::string(": ") + std::strerror(errno) : ""), 4);
}

}  // namespace

int main(int argc, char** argv) {
    // Before any file is written, for every subcommand (info --json > file too).
    vdbmarch::installFileSizeLimitHandler();
    return CliLog::instance().close(checkStdout(runMain(argc, argv)));
}
