// vdbmarch merge TILES... -o FULL: the tiles or crops of one frame joined into its EXR.
#include "Subcommand.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/io/exr/ExrMerge.h"

namespace vdbmarch::cli {

namespace {

class MergeSubcommand : public Subcommand {
public:
    void add(CLI::App& app, const std::function<std::string()>& footer) override {
        mApp = app.add_subcommand("merge", "join the tiles or crops of one frame into its full EXR");
        mApp->footer(footer);
        mApp->add_option("tiles", mInputs, "the tile EXRs (from --tile or --crop of the same scene)")->required();
        mApp->add_option("-o,--output", mOutput, "the full frame's EXR")->required();
    }

    int run() override {
        installSignalCleanup();
        mergeTiles(mInputs, mOutput);
        return 0;
    }

private:
    std::vector<std::string> mInputs;
    std::string mOutput;
};

}  // namespace

std::unique_ptr<Subcommand> makeMergeSubcommand() { return std::make_unique<MergeSubcommand>(); }

}  // namespace vdbmarch::cli
