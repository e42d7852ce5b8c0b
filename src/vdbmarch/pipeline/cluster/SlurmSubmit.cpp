#include "vdbmarch/pipeline/cluster/SlurmSubmit.h"

#include <fmt/format.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/sequence/FrameList.h"
#include "vdbmarch/pipeline/sequence/FramePattern.h"

namespace vdbmarch {
namespace {

namespace fs = std::filesystem;

/// The render arguments with -o and --frames taken out (submit sets them per task).
struct RenderArgs {
    std::vector<std::string> common;
    std::string output, frames;
    bool preview = false;
    bool deep = false;
    bool framing = false;  ///< the command chose its own --framing
};

/// The value of `flag` at args[i] ("--flag V" or "--flag=V"; "-oV" for short ones), if it is there.
bool takeValue(const std::vector<std::string>& args, std::size_t& i, const std::string& flag, std::string& value) {
    const std::string& a = args[i];
    if (a == flag) {
        if (i + 1 >= args.size()) throw usageError(fmt::format("submit: {} needs a value", flag));
        value = args[++i];
        return true;
    }
    if (flag.size() > 2 && a.rfind(flag + "=", 0) == 0) {
        value = a.substr(flag.size() + 1);
        return true;
    }
    if (flag.size() == 2 && a.size() > 2 && a.rfind(flag, 0) == 0) {
        value = a.substr(2);
        return true;
    }
    return false;
}

RenderArgs splitRenderArgs(const SubmitRequest& r) {
    if (r.renderArgs.empty() || r.renderArgs[0] != "render")
        throw usageError("submit: give the render command after --, e.g. vdbmarch submit --frames 1-8 -- render "
                         "'in.$F4.vdb' -o 'out.####.exr'");
    RenderArgs out;
    const auto& a = r.renderArgs;
    for (std::size_t i = 1; i < a.size(); ++i) {
        std::string v;
        if (takeValue(a, i, "-o", v) || takeValue(a, i, "--output", v)) {
            out.output = v;
            continue;
        }
        if (takeValue(a, i, "--frames", v)) {
            out.frames = v;
            continue;
        }
        for (const char* own : {"--tile", "--crop", "--progress", "--log-format", "--log-file"})
            if (a[i] == own || a[i].rfind(std::string(own) + "=", 0) == 0)
                throw usageError(fmt::format("submit: the render command cannot take {}; submit sets it for each "
                                             "task (use --tiles N for tiles)",
                                             own));
        if (a[i] == "--skip-existing") continue;  // every task has it
        if (a[i] == "--framing" || a[i].rfind("--framing=", 0) == 0) out.framing = true;
        if (a[i] == "--preview" || a[i].rfind("--preview=", 0) == 0) out.preview = true;
        if (a[i] == "--deep" || a[i].rfind("--deep=", 0) == 0) out.deep = true;
        out.common.push_back(a[i]);
    }
    if (out.output.empty()) throw usageError("submit: the render command has no -o OUT.exr");
    return out;
}

/// Frame 12, tile 2 of 4 -> "f12.tile2of4.exr" (a still: "tile2of4.exr"): the frame is
/// written out, never a field, so every frame's tiles are files of their own wherever
/// -o holds its field, and the name cannot be read as a pattern.
std::string tileName(int frame, int tile, int tiles) {
    return frame >= 0 ? fmt::format("f{}.tile{}of{}.exr", frame, tile, tiles) : fmt::format("tile{}of{}.exr", tile, tiles);
}

std::string quoted(const std::vector<std::string>& args) {
    std::string out;
    for (const auto& a : args) out += (out.empty() ? "" : " ") + shellQuote(a);
    return out;
}

// Through a PendingFile like every output: a script is whole or absent (a file-size
// limit or a full disk is exit 4), and a FIFO or a link left at its name is replaced,
// never opened.
void writeScript(const std::string& path, const std::string& header, const std::vector<std::string>& tasks) {
    PendingFile pending(path);
    {
        errno = 0;  // the first failed write's cause survives in it: a failed stream writes no more
        std::ofstream f(pending.tempPath());
        f << header << "case \"$SLURM_ARRAY_TASK_ID\" in\n";
        for (std::size_t i = 0; i < tasks.size(); ++i) f << i << ") " << tasks[i] << " ;;\n";
        f << "*) echo \"vdbmarch submit: no task $SLURM_ARRAY_TASK_ID in this array\" >&2; exit 2 ;;\nesac\n";
        f.close();
        if (!f)
            throw outputError(fmt::format("submit: cannot write '{}'{}", path,
                                          errno ? std::string(": ") + std::strerror(errno) : std::string()));
    }
    std::error_code ec;
    fs::permissions(pending.tempPath(),
                    fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec | fs::perms::others_read |
                        fs::perms::others_exec,
                    ec);
    if (ec) throw outputError(fmt::format("submit: cannot make '{}' executable: {}", path, ec.message()));
    pending.commit();
}

std::string scriptHeader(const SubmitRequest& r, const std::string& role) {
    return fmt::format(
        "#!/bin/sh\n"
        "# Written by vdbmarch submit: the {} array of job {}, one task a case below; submitted with\n"
        "# sbatch --array and --output on its command line. By hand: SLURM_ARRAY_TASK_ID=0 sh THIS\n"
        "set -eu\ncd {}\nV={}\n",
        role, r.jobName, shellQuote(fs::current_path().string()), shellQuote(r.executable));
}

ArrayJob arrayJob(const SubmitRequest& r, const fs::path& dir, const std::string& role, std::size_t tasks) {
    ArrayJob job;
    job.name = role;
    job.script = (dir / (role + ".sbatch")).string();
    job.tasks = int(tasks);
    job.options = {"--job-name=" + r.jobName + "-" + role, fmt::format("--array=0-{}", tasks - 1),
                   "--output=" + (dir / "logs" / (role + "-%a.out")).string(), "--requeue"};
    return job;
}

}  // namespace

std::string shellQuote(const std::string& text) {
    std::string out = "'";
    for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

SubmitPlan writeSubmitPlan(const SubmitRequest& r) {
    const RenderArgs args = splitRenderArgs(r);
    if (r.chunk < 1) throw usageError("submit --chunk: must be at least 1");
    if (r.tiles < 0 || r.tiles > 65536) throw usageError("submit --tiles: must be in [0, 65536]");
    const bool tiled = r.tiles > 1;
    if (tiled && args.preview)
        throw usageError("submit: --tiles with --preview: tiles have no preview; make it from the merged EXR");
    if (tiled && args.deep)
        throw usageError("submit: --tiles with --deep: merge joins flat tiles only; submit deep frames whole");
    const std::string frameText = !r.frames.empty() ? r.frames : args.frames;
    const FramePattern output = FramePattern::parse(args.output, "-o");
    std::vector<int> frames;
    if (!frameText.empty()) frames = parseFrameList(frameText, "--frames");
    else if (output.hasField()) throw usageError("submit: -o has a frame field; give --frames");
    if (r.jobName.empty() || r.jobName.size() > 64 ||
        r.jobName.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") !=
            std::string::npos)
        throw usageError(fmt::format("submit --job-name '{}': use 1 to 64 letters, digits, '.', '_' or '-'",
                                     singleLine(r.jobName, 80)));
    const std::size_t tasks = tiled ? std::max<std::size_t>(frames.size(), 1) * std::size_t(r.tiles)
                                    : (std::max<std::size_t>(frames.size(), 1) + std::size_t(r.chunk) - 1) /
                                          std::size_t(r.chunk);
    if (tasks > kMaxArrayTasks)
        throw usageError(fmt::format("submit: {} tasks, over the limit of {}; raise --chunk or lower --tiles", tasks,
                                     kMaxArrayTasks));
    if (r.jobDir.empty()) throw usageError("submit: no job folder");
    if (r.executable.empty()) throw Error(ErrorKind::Other, "submit: cannot find the running vdbmarch executable");

    const fs::path dir = fs::absolute(r.jobDir);
    std::error_code ec;
    fs::create_directories(dir / "logs", ec);
    if (!ec && tiled) fs::create_directories(dir / "tiles", ec);
    if (ec) throw outputError(fmt::format("submit: cannot create '{}': {}", dir.string(), ec.message()));
    const std::string logs = (dir / "logs").string();
    // Tasks of one sequence frame alike: on its first frame, as a single run would.
    const std::string framing =
        !frames.empty() && !args.framing ? fmt::format(" --framing {}", frames.front()) : std::string();
    const std::string common = "\"$V\" render " + quoted(args.common) + framing;
    const auto logFlags = [&](std::size_t task) {
        return fmt::format(" --skip-existing --progress alfred --log-format json --log-file {}",
                           shellQuote(fmt::format("{}/render-{}.jsonl", logs, task)));
    };

    std::vector<std::string> renderTasks, mergeTasks;
    // A still is one "frame" without --frames.
    const std::vector<int> units = frames.empty() ? std::vector<int>{-1} : frames;
    if (!tiled) {
        for (std::size_t i = 0; i < units.size(); i += std::size_t(r.chunk)) {
            const std::vector<int> chunk(units.begin() + long(i),
                                         units.begin() + long(std::min(units.size(), i + std::size_t(r.chunk))));
            std::string t = common + " -o " + shellQuote(args.output);
            if (!frames.empty()) t += " --frames " + frameListText(chunk);
            renderTasks.push_back("exec " + t + logFlags(renderTasks.size()));
        }
    } else {
        for (int f : units) {
            std::vector<std::string> tilePaths;
            for (int i = 0; i < r.tiles; ++i) {
                const std::string tile = (dir / "tiles" / tileName(f, i, r.tiles)).string();
                std::string t = common + " -o " + shellQuote(tile) + fmt::format(" --tile {}/{}", i, r.tiles);
                if (f >= 0) t += fmt::format(" --frames {}", f);
                renderTasks.push_back("exec " + t + logFlags(renderTasks.size()));
                tilePaths.push_back(tile);
            }
            mergeTasks.push_back("exec \"$V\" merge " + quoted(tilePaths) + " -o " +
                                 shellQuote(f >= 0 ? output.at(f) : args.output));
        }
    }
    SubmitPlan plan;
    plan.render = arrayJob(r, dir, "render", renderTasks.size());
    writeScript(plan.render.script, scriptHeader(r, "render"), renderTasks);
    if (tiled) {
        plan.merge = arrayJob(r, dir, "merge", mergeTasks.size());
        writeScript(plan.merge.script, scriptHeader(r, "merge"), mergeTasks);
    }
    return plan;
}

std::vector<std::string> submitPlan(const SubmitPlan& plan, const SubmitRequest& r) {
    const auto sbatch = [&](const ArrayJob& job, const std::string& extra) {
        std::string cmd = "sbatch --parsable" + extra;
        for (const auto& a : job.options) cmd += " " + shellQuote(a);
        for (const auto& a : r.sbatchArgs) cmd += " " + shellQuote(a);
        cmd += " " + shellQuote(job.script) + " 2>&1";
        std::FILE* p = ::popen(cmd.c_str(), "r");
        if (!p) throw Error(ErrorKind::Other, "submit: cannot run sbatch");
        std::string out;
        char buf[4096];
        while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
        const int status = ::pclose(p);
        while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
        if (status != 0 || out.empty())
            throw Error(ErrorKind::Other, fmt::format("submit: sbatch of the {} array failed{}: {}", job.name,
                                                      WIFEXITED(status) && WEXITSTATUS(status) == 127
                                                          ? " (is Slurm installed? sbatch not found)"
                                                          : "",
                                                      singleLine(out.empty() ? "no job id" : out)));
        // --parsable prints "ID" or "ID;CLUSTER" on its last line.
        const std::string last = out.substr(out.rfind('\n') == std::string::npos ? 0 : out.rfind('\n') + 1);
        return last.substr(0, last.find(';'));
    };
    std::vector<std::string> ids{sbatch(plan.render, "")};
    if (plan.merge.tasks > 0) ids.push_back(sbatch(plan.merge, " --dependency=afterok:" + ids[0]));
    return ids;
}

}  // namespace vdbmarch
