/// @file ReadableInstall_test.cpp
/// Cases that run vdbmarch as another user (nobody, when the tests run as root, since
/// root ignores permissions) pass wherever the README's commands run (issue #23 item 8):
/// they run a copy of the build's binary, modules and colour config in a folder that
/// user can read, never the build tree itself, which may sit in a home folder of mode
/// 0700. And a module that is there but unreadable is named with its error.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

using test::CliRun;
using test::q;
namespace fs = std::filesystem;

/// The binary's folder copied with what it loads beside it (lib/vdbmarch, share/vdbmarch)
/// into `dir`, everything readable by all; returns the copied binary.
std::string readableCopy(const std::string& dir) {
    const fs::path build(VDBMARCH_BUILD_DIR);
    const fs::path bin = dir + "/bin";
    fs::create_directories(bin);
    fs::copy_file(VDBMARCH_BINARY, bin / "vdbmarch");
    for (const char* sub : {"lib/vdbmarch", "share/vdbmarch"}) {
        fs::create_directories(bin / sub);
        fs::copy(build / sub, bin / sub, fs::copy_options::recursive);
    }
    EXPECT_EQ(test::shell("chmod -R a+rX " + q(dir)), 0);
    return (bin / "vdbmarch").string();
}

struct AnotherUser : test::GuardBox {
    std::string binary;
    /// `setpriv` to nobody when running as root, else nothing (permissions apply to us).
    std::string asUser = ::geteuid() == 0 ? "setpriv --reuid=65534 --regid=65534 --clear-groups " : "";
    AnotherUser() {
        // tempDir() and the scratch folder are made 0700 by mkdtemp.
        for (const std::string& d : {test::tempDir(), dir.path()}) ::chmod(d.c_str(), 0755);
        binary = readableCopy(dir.file("install"));
    }
    CliRun run(const std::string& args) const {
        const std::string err = dir.file("run.err");
        const int status =
            std::system(("cd " + q(dir.path()) + " && timeout -k 5 60 " + asUser + q(binary) + " " + args + " 2>" +
                         q(err) + " >/dev/null")
                            .c_str());
        CliRun r;
        r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.err = test::readFile(err);
        fs::remove(err);
        return r;
    }
};

TEST(ReadableInstall, FailedWriteNamesTheUsersPathNotTheTemporary) {
    AnotherUser u;
    // A folder the EXR's temporary cannot be created in once the render starts is hard to
    // arrange; a read-only folder is checked up front. Both name the user's path.
    const std::string locked = u.dir.file("locked");
    fs::create_directory(locked);
    ::chmod(locked.c_str(), 0555);
    const CliRun r = u.run(u.render("-o " + q(locked + "/out.exr")));
    ::chmod(locked.c_str(), 0755);
    EXPECT_TRUE(test::refusedWith(r, 4, {locked + "/out.exr", "not writable"})) << r.err;
    EXPECT_FALSE(test::contains(r.err, "vdbmarch-tmp")) << r.err;
    EXPECT_TRUE(fs::is_empty(locked));
}

TEST(ReadableInstall, AnUnreadableModuleIsNamedWithItsError) {
    AnotherUser u;
    const std::string module = u.dir.file("install/bin/lib/vdbmarch/vdbmarch_volume.so");
    ASSERT_TRUE(fs::exists(module));
    ::chmod(module.c_str(), 0);
    const CliRun r = u.run(u.render("-o out.exr"));
    ::chmod(module.c_str(), 0644);
    EXPECT_TRUE(test::refusedWith(r, 1, {"volume module '" + module + "' cannot be read", "Permission denied"}))
        << r.err;
    EXPECT_FALSE(test::contains(r.err, "reinstall")) << r.err;
}

}  // namespace
}  // namespace vdbmarch
