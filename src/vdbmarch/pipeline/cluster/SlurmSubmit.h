#pragma once
/// @file SlurmSubmit.h
/// `vdbmarch submit`: a render command with frames and/or tiles turned into Slurm job
/// arrays — one task per chunk of frames or per tile of a frame, each rendering with
/// --skip-existing so a requeued task resumes, and a merge array that depends on the
/// render array when there are tiles. docs/pipeline.md.
#include <string>
#include <vector>

namespace vdbmarch {

struct SubmitRequest {
    std::vector<std::string> renderArgs;  ///< after `--`: "render", then its arguments
    std::string frames;                   ///< FrameList text; empty: the render's --frames, else a still
    int chunk = 1;                        ///< frames per task
    int tiles = 0;                        ///< > 1: tiles per frame, joined by a merge job
    std::string jobName = "vdbmarch";     ///< letters, digits, '.', '_', '-'; at most 64
    std::string jobDir;                   ///< scripts, tile EXRs and logs; must be on storage every node sees
    std::vector<std::string> sbatchArgs;  ///< given to every sbatch call, e.g. --partition=farm
    std::string executable;               ///< the vdbmarch the tasks run (absolute)
};

/// One job array: its script, how many tasks it has, and its sbatch options (given on
/// sbatch's command line, not as #SBATCH lines, so no path or name is parsed from text).
struct ArrayJob {
    std::string name;    ///< "render" or "merge"
    std::string script;  ///< path of the sbatch script written
    int tasks = 0;
    std::vector<std::string> options;  ///< --job-name, --array, --output, --requeue
};

/// Most tasks one array may have (Slurm's own MaxArraySize is usually far lower).
inline constexpr std::size_t kMaxArrayTasks = 100000;

struct SubmitPlan {
    ArrayJob render;
    ArrayJob merge;  ///< tasks = 0 without tiles
};

/// @brief Checks the request (usageError naming the flag), creates jobDir/{logs,tiles} and
/// writes the scripts: the render array runs `vdbmarch render ARGS --frames CHUNK
/// [--tile I/N -o TILE] --skip-existing --progress alfred --log-format json --log-file
/// LOG`; the merge array runs `vdbmarch merge` over a frame's tiles into the render's -o.
SubmitPlan writeSubmitPlan(const SubmitRequest& request);

/// @brief `text` quoted for a POSIX shell: 'it'\''s'.
std::string shellQuote(const std::string& text);

/// @brief Submits the plan with `sbatch --parsable` (the merge with
/// --dependency=afterok:RENDER), returning the job ids, render's first. Errors: Error
/// (Other) naming sbatch's message.
std::vector<std::string> submitPlan(const SubmitPlan& plan, const SubmitRequest& request);

}  // namespace vdbmarch
