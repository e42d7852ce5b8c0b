// vdbmarch info FILE [--json]: the grids of a .vdb file.
#include <iostream>
#include <optional>
#include <vector>

#include "Subcommand.h"
#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"
#include "vdbmarch/pipeline/modules/VolumeModule.h"

namespace vdbmarch::cli {

namespace {

class InfoSubcommand : public Subcommand {
public:
    void add(CLI::App& app, const std::function<std::string()>& footer) override {
        mApp = app.add_subcommand("info", "list the grids of a .vdb file");
        mApp->footer(footer);
        mApp->add_option("input", mInput, "the .vdb file")->required();
        mApp->add_flag("--json", mJson, "machine-readable JSON");
        mApp->add_flag("--verify", mVerify, "also decode every grid's voxel values with OpenVDB, as a render reads "
                                            "them (default: the file's structure, topology and metadata, checked "
                                            "byte by byte without decoding values)");
    }

    int run() override {
        // The pre-read describes files as OpenVDB writes them, in milliseconds and without
        // loading OpenVDB; the volume module reads what it cannot, and verifies.
        std::optional<std::vector<GridReport>> grids;
        if (!mVerify) grids = reportsFromLayout(mInput, readVdbLayout(mInput));
        if (!grids) grids = volumeModule().inspect(mInput);
        std::cout << (mJson ? infoJson(mInput, *grids) : infoText(mInput, *grids));
        return 0;
    }

private:
    std::string mInput;
    bool mJson = false, mVerify = false;
};

}  // namespace

std::unique_ptr<Subcommand> makeInfoSubcommand() { return std::make_unique<InfoSubcommand>(); }

}  // namespace vdbmarch::cli
