// vdbmarch submit [options] -- render ...: a render's frames and tiles as Slurm job arrays.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>

#include "Subcommand.h"
#include "vdbmarch/pipeline/cluster/SlurmSubmit.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/scene/SceneFlags.h"

namespace vdbmarch::cli {

namespace {

class SubmitSubcommand : public Subcommand {
public:
    void add(CLI::App& app, const std::function<std::string()>& footer) override {
        mApp = app.add_subcommand(
            "submit", "run a render's frames and/or tiles as Slurm job arrays: vdbmarch submit [options] -- render ...");
        mApp->footer(footer);
        mApp->add_option("--frames", mRequest.frames, "frames (default: the render's --frames; none: a still)");
        mApp->add_option("--chunk", mChunk, "frames per task (default: 1)");
        mApp->add_option("--tiles", mTiles, "split each frame into N row tiles, joined by a dependent merge job");
        mApp->add_option("--job-name", mRequest.jobName, "Slurm job name prefix (default: vdbmarch)");
        mApp->add_option("--job-dir", mRequest.jobDir, "folder for the scripts, tiles and logs, on storage every "
                                                       "node sees (default: ./vdbmarch-jobs/NAME-TIME)");
        mApp->add_option("--sbatch-arg", mRequest.sbatchArgs, "an sbatch option for both jobs, repeatable, e.g. "
                                                              "--sbatch-arg=--partition=farm")
            ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
            ->allow_extra_args(false);  // one value each time: `--sbatch-arg X -- render ...` keeps its `--`
        mApp->add_flag("--dry-run", mDryRun, "write the scripts and print their paths; submit nothing");
        mApp->add_option("command", mRequest.renderArgs, "the render command after --")->required();
    }

    int run() override {
        installSignalCleanup();
        SubmitRequest request = mRequest;
        request.chunk = int(parseIntegerFlag("--chunk", mChunk, 1, 1000000));
        request.tiles = int(parseIntegerFlag("--tiles", mTiles, 0, 65536));
        std::error_code ec;
        request.executable = std::filesystem::canonical("/proc/self/exe", ec).string();
        if (request.jobDir.empty()) {
            const std::time_t now = std::time(nullptr);
            char stamp[32];
            std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
            request.jobDir = fmt::format("vdbmarch-jobs/{}-{}-{}", request.jobName, stamp, ::getpid());
        }
        const SubmitPlan plan = writeSubmitPlan(request);
        if (mDryRun) {
            std::cout << plan.render.script << "\n";
            if (plan.merge.tasks > 0) std::cout << plan.merge.script << "\n";
            return 0;
        }
        const std::vector<std::string> ids = submitPlan(plan, request);
        std::cout << "render " << ids[0] << "\n";
        if (ids.size() > 1) std::cout << "merge " << ids[1] << "\n";
        const std::string mergeJob =
            ids.size() > 1 ? fmt::format(" and merge job {} ({} tasks, after {})", ids[1], plan.merge.tasks, ids[0]) : "";
        std::fprintf(stderr, "vdbmarch: submitted render job %s (%d tasks)%s; scripts and logs in %s\n", ids[0].c_str(),
                     plan.render.tasks, mergeJob.c_str(),
                     std::filesystem::absolute(request.jobDir).lexically_normal().c_str());
        return 0;
    }

private:
    SubmitRequest mRequest;
    std::string mChunk = "1", mTiles = "0";
    bool mDryRun = false;
};

}  // namespace

std::unique_ptr<Subcommand> makeSubmitSubcommand() { return std::make_unique<SubmitSubcommand>(); }

}  // namespace vdbmarch::cli
