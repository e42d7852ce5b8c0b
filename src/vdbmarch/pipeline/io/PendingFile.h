#pragma once
/// @file PendingFile.h
/// Atomic outputs: write to a hidden temporary beside the target, fsync it and rename it
/// on success, so a failed, interrupted or killed render never leaves a truncated image
/// under the real name; several outputs are committed together, all or none.
#include <string>
#include <vector>

namespace vdbmarch {

/// @brief A temporary file that becomes `finalPath` on commit() and is removed otherwise.
class PendingFile {
public:
    /// @brief Chooses `dir/.name.vdbmarch-tmp-<pid>-<n>.ext` (same folder, so the rename
    /// is atomic; same extension, so OIIO picks the format; `name` shortened so that the
    /// whole stays within NAME_MAX) and registers it for signal cleanup. Creates nothing.
    explicit PendingFile(const std::string& finalPath);
    /// @brief Removes the temporary file unless commit() succeeded.
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;

    /// @brief Where the writer should write.
    const std::string& tempPath() const { return mTempPath; }
    /// @brief Where the file ends up.
    const std::string& finalPath() const { return mFinalPath; }
    /// @brief commitTogether() of this file alone.
    void commit();

private:
    friend void commitTogether(const std::vector<PendingFile*>& files);
    std::string mFinalPath;
    std::string mTempPath;
    int mSlot = -1;
    bool mCommitted = false;
};

/// @brief Moves every temporary onto its final path, or none: each temporary is fsynced,
/// each existing target is first kept as a hidden hard-linked backup, the temporaries are
/// renamed into place and their folders fsynced; if any step fails, the targets already
/// replaced get their old files back (or are removed when there was none) and an
/// outputError names the user's path. SIGINT/SIGTERM/SIGHUP arriving meanwhile are
/// deferred to the end, so a signal never splits a commit.
/// @note A SIGKILL between two renames can leave one output new and one old, each whole.
void commitTogether(const std::vector<PendingFile*>& files);

/// @brief `dir/.name<tag><pid>-<n>.ext` beside `finalPath`, `name` shortened (never inside
/// a UTF-8 character) so that the file name fits NAME_MAX; `tag` is e.g. ".vdbmarch-tmp-".
std::string hiddenSibling(const std::string& finalPath, const std::string& tag);

/// @brief Throws outputError unless `outputPath`'s folder exists and is writable,
/// `outputPath` is not itself a directory and its file name fits the folder's NAME_MAX;
/// meant to run before a long render.
void checkWritableDirectory(const std::string& outputPath);

/// @brief Installs SIGINT/SIGTERM/SIGHUP (and SIGQUIT, SIGPIPE, SIGXCPU, SIGALRM, SIGUSR1,
/// SIGUSR2) handlers that unlink every live PendingFile's
/// temporary and then re-raise the signal with its default action (an ignored signal,
/// e.g. under nohup, stays ignored), and installFileSizeLimitHandler(). Idempotent.
void installSignalCleanup();

/// @brief In a forked child: every signal installSignalCleanup() and
/// installFileSizeLimitHandler() handle back to its default action, so the child never
/// removes the parent's temporaries and dies of its limits as the parent expects.
void restoreDefaultSignals();

/// @brief Makes a file-size limit (`ulimit -f`, RLIMIT_FSIZE) a failed write (EFBIG), which
/// every writer reports as an output error, instead of death by SIGXFSZ: a handler that
/// does nothing, so children started by exec get the default action back.
void installFileSizeLimitHandler();

}  // namespace vdbmarch
