#pragma once
// One row of the CLI's table of subcommands: its flags, and what it runs once they parse.
#include <CLI/CLI.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace vdbmarch::cli {

class Subcommand {
public:
    virtual ~Subcommand() = default;
    /// @brief Adds the subcommand and its flags to `app`; `footer` is the help's footer.
    virtual void add(CLI::App& app, const std::function<std::string()>& footer) = 0;
    /// @brief Runs it after a successful parse; returns the exit code, throws vdbmarch::Error.
    virtual int run() = 0;
    /// @brief The CLI11 subcommand add() made.
    CLI::App* app() const { return mApp; }

protected:
    CLI::App* mApp = nullptr;
};

std::unique_ptr<Subcommand> makeRenderSubcommand();
std::unique_ptr<Subcommand> makeInfoSubcommand();
std::unique_ptr<Subcommand> makeMergeSubcommand();
std::unique_ptr<Subcommand> makeSubmitSubcommand();

}  // namespace vdbmarch::cli
