#include "pipeline/io/OutputTestSupport.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/PendingFile.h"

#include <gtest/gtest.h>
#include <grp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace vdbmarch {
namespace {

using test::readText;
using test::ScratchDir;
using test::writeText;
namespace fs = std::filesystem;

template <typename F>
ErrorKind kindThrownBy(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind();
    }
    ADD_FAILURE() << "no vdbmarch::Error thrown";
    return ErrorKind::Other;
}

TEST(PendingFile, TempPathIsHiddenBesideTargetAndKeepsExtension) {
    ScratchDir dir;
    PendingFile a(dir.file("beauty.exr"));
    PendingFile b(dir.file("beauty.exr"));
    const fs::path temp(a.tempPath());
    EXPECT_EQ(temp.parent_path(), fs::path(dir.path()));
    EXPECT_EQ(temp.extension(), ".exr");
    const std::string prefix = ".beauty.vdbmarch-tmp-" + std::to_string(::getpid()) + "-";
    EXPECT_EQ(temp.filename().string().rfind(prefix, 0), 0u) << a.tempPath();
    EXPECT_NE(a.tempPath(), b.tempPath());
    EXPECT_EQ(a.finalPath(), dir.file("beauty.exr"));
    EXPECT_TRUE(dir.entries().empty()) << "constructing must not create files";
}

TEST(PendingFile, UncommittedTempIsRemoved) {
    ScratchDir dir;
    {
        PendingFile pending(dir.file("out.png"));
        writeText(pending.tempPath(), "partial");
        ASSERT_TRUE(fs::exists(pending.tempPath()));
    }
    EXPECT_TRUE(dir.entries().empty());
}

TEST(PendingFile, CommitRenamesOntoFinalPathReplacingOldFile) {
    ScratchDir dir;
    const std::string final = dir.file("out.exr");
    writeText(final, "old");
    {
        PendingFile pending(final);
        writeText(pending.tempPath(), "new");
        pending.commit();
        EXPECT_FALSE(fs::exists(pending.tempPath()));
    }
    EXPECT_EQ(readText(final), "new");
    EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.exr"});
}

TEST(PendingFile, CommitFailureIsOutputErrorNamingPath) {
    ScratchDir dir;
    const std::string final = dir.file("never-written.exr");
    PendingFile pending(final);
    try {
        pending.commit();  // the writer never produced the temp file
        FAIL() << "commit of a missing temp file succeeded";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Output);
        EXPECT_NE(std::string(e.what()).find(final), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
    }
}

TEST(PendingFile, LongBasenameKeepsTheTemporaryWithinNameMax) {
    ScratchDir dir;
    // 250 bytes: a legal name whose old temporary (".name.vdbmarch-tmp-PID-N.exr") was not.
    const std::string final = dir.file(std::string(246, 'n') + ".exr");
    {
        PendingFile pending(final);
        const fs::path temp(pending.tempPath());
        EXPECT_LE(temp.filename().string().size(), 255u) << temp.filename();
        EXPECT_EQ(temp.extension(), ".exr");
        EXPECT_EQ(temp.filename().string().rfind(".nnnn", 0), 0u) << "keeps a recognisable prefix";
        writeText(pending.tempPath(), "new");
        pending.commit();
    }
    EXPECT_EQ(readText(final), "new");
    EXPECT_EQ(dir.entries().size(), 1u);
}

TEST(PendingFile, ShortenedNamesNeverCutAUtf8Character) {
    ScratchDir dir;
    std::string stem;
    while (stem.size() < 240) stem += "\xc3\xa9";  // é, two bytes
    const PendingFile pending(dir.file(stem + ".exr"));
    const std::string name = fs::path(pending.tempPath()).filename().string();
    EXPECT_LE(name.size(), 255u);
    const std::string kept = name.substr(1, name.find(".vdbmarch-tmp-") - 1);
    EXPECT_EQ(kept.size() % 2, 0u) << "a cut é would leave an odd byte count";
    EXPECT_EQ(stem.rfind(kept, 0), 0u);
}

TEST(CommitTogether, ReplacesEveryTargetAndLeavesNoBackup) {
    ScratchDir dir;
    const std::string a = dir.file("a.exr"), b = dir.file("b.png");
    writeText(a, "oldA");
    {
        PendingFile pa(a), pb(b);
        writeText(pa.tempPath(), "newA");
        writeText(pb.tempPath(), "newB");
        commitTogether({&pa, &pb});
    }
    EXPECT_EQ(readText(a), "newA");
    EXPECT_EQ(readText(b), "newB");
    EXPECT_EQ(dir.entries().size(), 2u) << "no temporary or backup left";
}

TEST(CommitTogether, AFailingSecondTargetKeepsTheFirstTargetsOldFile) {
    // The EXR is committed first; when the preview's commit then fails, the user's old EXR
    // must come back (before, the new EXR was deleted after it had replaced the old one).
    for (const bool hadOld : {true, false}) {
        ScratchDir dir;
        const std::string a = dir.file("a.exr"), b = dir.file("b.png");
        if (hadOld) writeText(a, "oldA");
        {
            PendingFile pa(a), pb(b);
            writeText(pa.tempPath(), "newA");
            writeText(pb.tempPath(), "newB");
            fs::create_directory(b);  // appears after the up-front checks: its commit fails
            writeText(b + "/keep", "x");
            try {
                commitTogether({&pa, &pb});
                ADD_FAILURE() << "committing onto a folder succeeded";
            } catch (const Error& e) {
                EXPECT_EQ(e.kind(), ErrorKind::Output);
                EXPECT_NE(std::string(e.what()).find(b), std::string::npos) << e.what();
                EXPECT_EQ(std::string(e.what()).find("vdbmarch-tmp"), std::string::npos) << e.what();
            }
        }
        if (hadOld) EXPECT_EQ(readText(a), "oldA");
        else EXPECT_FALSE(fs::exists(a)) << "a target that did not exist is removed again";
        EXPECT_TRUE(fs::is_directory(b));
        EXPECT_EQ(readText(b + "/keep"), "x");
        std::vector<std::string> names = dir.entries();
        std::sort(names.begin(), names.end());
        const std::vector<std::string> expected =
            hadOld ? std::vector<std::string>{"a.exr", "b.png"} : std::vector<std::string>{"b.png"};
        EXPECT_EQ(names, expected) << "temporaries and backups are gone";
    }
}

TEST(CommitTogether, AMissingTemporaryChangesNothing) {
    ScratchDir dir;
    const std::string a = dir.file("a.exr"), b = dir.file("b.png");
    writeText(a, "oldA");
    writeText(b, "oldB");
    {
        PendingFile pa(a), pb(b);
        writeText(pa.tempPath(), "newA");  // b's writer never produced its file
        EXPECT_THROW(commitTogether({&pa, &pb}), Error);
    }
    EXPECT_EQ(readText(a), "oldA");
    EXPECT_EQ(readText(b), "oldB");
    EXPECT_EQ(dir.entries().size(), 2u);
}

TEST(CheckWritableDirectory, RejectsFileNamesOverNameMax) {
    ScratchDir dir;
    EXPECT_NO_THROW(checkWritableDirectory(dir.file(std::string(251, 'x') + ".exr")));
    const std::string tooLong = dir.file(std::string(252, 'x') + ".exr");
    try {
        checkWritableDirectory(tooLong);
        FAIL() << "a 256-byte file name was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Output);
        EXPECT_NE(std::string(e.what()).find(tooLong), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("255"), std::string::npos) << e.what();
    }
}

TEST(CheckWritableDirectory, AcceptsWritableFolder) {
    ScratchDir dir;
    EXPECT_NO_THROW(checkWritableDirectory(dir.file("out.exr")));
    EXPECT_TRUE(dir.entries().empty());
}

TEST(CheckWritableDirectory, RejectsMissingFolderDirectoryTargetAndFileAsFolder) {
    ScratchDir dir;
    writeText(dir.file("plain"), "x");
    fs::create_directory(dir.file("sub"));
    EXPECT_EQ(kindThrownBy([&] { checkWritableDirectory(dir.file("missing/out.exr")); }),
              ErrorKind::Output);
    EXPECT_EQ(kindThrownBy([&] { checkWritableDirectory(dir.file("sub")); }), ErrorKind::Output);
    EXPECT_EQ(kindThrownBy([&] { checkWritableDirectory(dir.file("plain/out.exr")); }),
              ErrorKind::Output);
}

TEST(CheckWritableDirectory, RejectsReadOnlyFolder) {
    ScratchDir dir;
    const std::string locked = dir.file("locked");
    fs::create_directory(locked);
    ::chmod(locked.c_str(), 0555);
    if (::geteuid() != 0) {
        EXPECT_EQ(kindThrownBy([&] { checkWritableDirectory(locked + "/out.exr"); }), ErrorKind::Output);
    } else {
        // Root ignores folder permissions (CI runs as root): the check runs in a child that
        // has dropped to nobody, and its exit status carries the error kind.
        ::chmod(dir.path().c_str(), 0755);
        const pid_t pid = ::fork();
        ASSERT_GE(pid, 0);
        if (pid == 0) {
            if (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(100);
            ::_exit(int(kindThrownBy([&] { checkWritableDirectory(locked + "/out.exr"); })));
        }
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        ASSERT_TRUE(WIFEXITED(status));
        EXPECT_NE(WEXITSTATUS(status), 100) << "could not drop to nobody";
        EXPECT_EQ(WEXITSTATUS(status), int(ErrorKind::Output));
    }
    ::chmod(locked.c_str(), 0755);
}

// Forks a child that leaves a temp file behind and kills itself with `sig`;
// returns the child's wait status.
int dieWithPendingFile(const ScratchDir& dir, int sig, bool cleanup) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (cleanup) installSignalCleanup();
        PendingFile pending(dir.file("render.exr"));
        writeText(pending.tempPath(), "half-written");
        ::kill(::getpid(), sig);
        ::_exit(0);  // not reached when the signal terminates the child
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
}

TEST(SignalCleanup, InterruptRemovesTempAndKeepsSignalStatus) {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        ScratchDir dir;
        const int status = dieWithPendingFile(dir, sig, true);
        ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
        EXPECT_EQ(WTERMSIG(status), sig);
        EXPECT_TRUE(dir.entries().empty()) << dir.entries().front();
    }
}

TEST(SignalCleanup, WithoutHandlersTheTempStays) {
    // The control for the test above: proves the child really leaves litter.
    ScratchDir dir;
    const int status = dieWithPendingFile(dir, SIGTERM, false);
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_EQ(dir.entries().size(), 1u);
}

}  // namespace
}  // namespace vdbmarch
