// vdbmarch info FILE [--json]: the grids of a .vdb file.
#include <iostream>

#include "Subcommand.h"
#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"

namespace vdbmarch::cli {

namespace {

class InfoSubcommand : public Subcommand {
public:
    void add(CLI::App& app, const std::function<std::string()>& footer) override {
        mApp = app.add_subcommand("info", "list the grids of a .vdb file");
        mApp->footer(footer);
        mApp->add_option("input", mInput, "the .vdb file")->required();
        mApp->add_flag("--json", mJson, "machine-readable JSON");
    }

    int run() override {
        const auto grids = inspectFile(mInput);
        std::cout << (mJson ? infoJson(mInput, grids) : infoText(mInput, grids));
        return 0;
    }

private:
    std::string mInput;
    bool mJson = false;
};

}  // namespace

std::unique_ptr<Subcommand> makeInfoSubcommand() { return std::make_unique<InfoSubcommand>(); }

}  // namespace vdbmarch::cli
