// vdbmarch info FILE [--json] [--verify] [--scene S] [σ flags]: the grids of a .vdb or .nvdb file.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <optional>
#include <vector>

#include "SceneFlagTable.h"
#include "Subcommand.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbInfo.h"
#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"
#include "vdbmarch/pipeline/modules/VolumeModule.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

namespace vdbmarch::cli {

namespace {

class InfoSubcommand : public Subcommand {
public:
    void add(CLI::App& app, const std::function<std::string()>& footer) override {
        mApp = app.add_subcommand("info", "list the grids of a .vdb or .nvdb file");
        mApp->footer(footer);
        mApp->add_option("input", mInput, "the .vdb or .nvdb file")->required();
        mApp->add_flag("--json", mJson, "machine-readable JSON");
        mApp->add_flag("--verify", mVerify, "read and decode every grid with OpenVDB, as a render reads them "
                                            "(default: the file's structure, topology, metadata and values, "
                                            "checked byte by byte by vdbmarch's own reader)");
        mApp->add_option("--scene", mScenePath, "scene file whose medium sets the sigma of the optical depth");
        mFlags.addMedium(*mApp);
    }

    int run() override {
        Scene scene;
        if (!mScenePath.empty()) scene = loadSceneFile(mScenePath);
        mFlags.applyMedium(*mApp, scene);
        scene.vdb = mInput;
        validateScene(scene);
        const InfoMedium medium{maxComponent(scene.medium.sigma_a + scene.medium.sigma_s), scene.medium.density_scale};

        // The pre-read describes files as OpenVDB writes them, values included, in
        // milliseconds and without loading OpenVDB; the volume module reads what it
        // cannot, and verifies.
        std::optional<std::vector<GridReport>> grids;
        // A .nvdb's own reader checks every grid's buffer (model.md §11): --verify adds nothing.
        if (isNvdbPath(mInput)) grids = reportsFromNvdb(mInput, readNvdbLayout(mInput));
        else if (!mVerify) grids = reportsFromLayout(mInput, readVdbLayout(mInput, /*decodeValues=*/true));
        if (!grids) grids = volumeModule().inspect(mInput);
        const bool anyReadable =
            grids->empty() || std::any_of(grids->begin(), grids->end(), [](const auto& g) { return g.unreadable.empty(); });
        if (!anyReadable)
            throw inputError(fmt::format("{}: no grid can be read ({})", mInput, grids->front().unreadable));
        std::cout << (mJson ? infoJson(mInput, *grids, medium) : infoText(mInput, *grids, medium));
        for (const auto& g : *grids)
            if (!g.unreadable.empty())
                std::cerr << fmt::format("vdbmarch: warning: {}: grid '{}' cannot be read ({})\n", mInput,
                                         g.entry.label(), g.unreadable);
        return 0;
    }

private:
    std::string mInput, mScenePath;
    bool mJson = false, mVerify = false;
    SceneFlagTable mFlags;
};

}  // namespace

std::unique_ptr<Subcommand> makeInfoSubcommand() { return std::make_unique<InfoSubcommand>(); }

}  // namespace vdbmarch::cli
