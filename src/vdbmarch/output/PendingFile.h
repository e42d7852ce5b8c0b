#pragma once
/// @file PendingFile.h
/// Atomic outputs: write to a hidden temporary beside the target, rename on success,
/// so a failed or interrupted render never leaves a truncated image under the real name.
#include <string>

namespace vdbmarch {

/// @brief A temporary file that becomes `finalPath` on commit() and is removed otherwise.
class PendingFile {
public:
    /// @brief Chooses `dir/.name.vdbmarch-tmp-<pid>-<n>.ext` (same folder, so the rename
    /// is atomic; same extension, so OIIO picks the format) and registers it for
    /// signal cleanup. Creates nothing on disk.
    explicit PendingFile(const std::string& finalPath);
    /// @brief Removes the temporary file unless commit() succeeded.
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;

    /// @brief Where the writer should write.
    const std::string& tempPath() const { return mTempPath; }
    /// @brief Where the file ends up.
    const std::string& finalPath() const { return mFinalPath; }
    /// @brief Renames the temporary onto the final path; throws outputError on failure.
    void commit();

private:
    std::string mFinalPath;
    std::string mTempPath;
    int mSlot = -1;
    bool mCommitted = false;
};

/// @brief Throws outputError unless `outputPath`'s folder exists and is writable and
/// `outputPath` is not itself a directory; meant to run before a long render.
void checkWritableDirectory(const std::string& outputPath);

/// @brief Installs SIGINT/SIGTERM handlers that unlink every live PendingFile's
/// temporary and then re-raise the signal with its default action. Idempotent.
void installSignalCleanup();

}  // namespace vdbmarch
