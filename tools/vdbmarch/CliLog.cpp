#include "CliLog.h"

#include <cerrno>
#include <cstring>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/GuardedFile.h"

namespace vdbmarch::cli {

CliLog& CliLog::instance() {
    static CliLog log;
    return log;
}

void CliLog::useJsonOnStderr() {
    mLog = std::make_unique<EventLog>(LogFormat::Json, stderr, stdout, ProgressStyle::None, false, false);
}

std::FILE* CliLog::openFile(const std::string& path) {
    std::string problem;
    mFile = openForAppend(path, problem);
    if (!mFile) {
        // Plain text even in JSON mode: the log that would hold the JSON is the problem.
        mLog.reset();
        throw outputError("--log-file: " + guardMessage("log file", path, problem, "write"));
    }
    mPath = path;
    return mFile;
}

int CliLog::fail(const std::string& message, int code) {
    if (mLog) {
        mLog->error(message, code);
        mLog->summary(nullptr, code, 0);
    } else {
        std::fprintf(stderr, "vdbmarch: error: %s\n", singleLine(message, 4000).c_str());
    }
    return code;
}

int CliLog::close(int code) {
    if (!mFile) return code;
    mLog.reset();
    errno = 0;
    const bool lost = std::fflush(mFile) != 0 || std::ferror(mFile) != 0;
    const int err = errno;
    const bool closeFailed = std::fclose(mFile) != 0;
    mFile = nullptr;
    if (!lost && !closeFailed) return code;
    std::fprintf(stderr, "vdbmarch: error: --log-file %s: the log could not be written in full: %s\n",
                 shownPath(mPath).c_str(), err ? std::strerror(err) : "a write failed");
    return code == 0 ? int(ErrorKind::Output) : code;
}

}  // namespace vdbmarch::cli
