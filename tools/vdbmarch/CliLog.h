#pragma once
// The CLI's log: plain text until `render` has read its flags, then the EventLog they ask
// for (text or JSON, stderr or --log-file). Every error leaves through fail().
#include <cstdio>
#include <memory>
#include <string>

#include "vdbmarch/pipeline/log/EventLog.h"

namespace vdbmarch::cli {

class CliLog {
public:
    /// The one log of the process.
    static CliLog& instance();

    EventLog* log() { return mLog.get(); }
    /// @brief Events go to `log` from now on (null: plain text on stderr again).
    void use(std::unique_ptr<EventLog> log) { mLog = std::move(log); }
    /// @brief A JSON log on stderr, for errors found before the log's flags are read.
    void useJsonOnStderr();
    /// @brief Opens --log-file for appending; throws an output error naming the problem.
    std::FILE* openFile(const std::string& path);
    bool hasFile() const { return mFile != nullptr; }

    /// @brief The error as one line (or a JSON error and summary); returns `code`.
    int fail(const std::string& message, int code);
    /// @brief Closes the log file: one that lost lines (a full disk) fails the run, since
    /// a farm must not trust it. Returns the exit code to use.
    int close(int code);

private:
    std::unique_ptr<EventLog> mLog;
    std::FILE* mFile = nullptr;
    std::string mPath;
};

}  // namespace vdbmarch::cli
