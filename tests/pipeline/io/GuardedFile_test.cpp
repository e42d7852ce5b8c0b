/// @file GuardedFile_test.cpp
/// The file guard on its own: what it refuses and how it says so, bounded reads, and the
/// shortened form of a path in an error line.
#include "vdbmarch/pipeline/io/GuardedFile.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "pipeline/io/OutputTestSupport.h"

namespace vdbmarch {
namespace {

using test::ScratchDir;

TEST(GuardedInput, RefusesWhatIsNotARegularFileAtOnce) {
    ScratchDir dir;
    const std::string fifo = dir.file("p.fifo");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const auto start = std::chrono::steady_clock::now();
    const struct {
        std::string path, problem;
    } cases[] = {{fifo, "is a FIFO or pipe, not a regular file"},
                 {"/dev/zero", "is a character device, not a regular file"},
                 {dir.path(), "is a directory, not a regular file"},
                 {dir.file("missing"), "no such file"},
                 {std::string("a\0b", 3), "the path contains a NUL byte"}};
    for (const auto& c : cases) {
        GuardedInput f(c.path);
        EXPECT_FALSE(f.ok()) << c.path;
        EXPECT_EQ(f.problem(), c.problem) << c.path;
    }
    EXPECT_TRUE(GuardedInput(dir.file("missing")).missing());
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(GuardedInput, ReadsAllWithinItsBoundAndNoMore) {
    ScratchDir dir;
    const std::string path = dir.file("t.bin");
    const std::string bytes("ab\0cd", 5);
    std::ofstream(path, std::ios::binary) << bytes;
    std::string out;
    GuardedInput f(path);
    ASSERT_TRUE(f.ok());
    EXPECT_EQ(f.size(), 5u);
    ASSERT_TRUE(f.readAll(5, out));
    EXPECT_EQ(out, bytes) << "a NUL byte is data, not the end";
    EXPECT_FALSE(f.readAll(4, out));
    EXPECT_EQ(f.problem(), "is 5 bytes, over the limit of 4 bytes");
    char two[2];
    EXPECT_TRUE(f.readAt(3, two, 2));
    EXPECT_EQ(std::string(two, 2), "cd");
    EXPECT_FALSE(f.readAt(4, two, 2));
    EXPECT_EQ(f.problem(), "ends early");
}

TEST(GuardedAppend, RefusesDevicesAndFifosAndCreatesFiles) {
    ScratchDir dir;
    const std::string fifo = dir.file("p.fifo");
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    std::string problem;
    EXPECT_EQ(openForAppend(fifo, problem), nullptr);
    EXPECT_EQ(problem, "is a FIFO or pipe, not a regular file");
    EXPECT_EQ(openForAppend("/dev/full", problem), nullptr);
    EXPECT_EQ(problem, "is a character device, not a regular file");
    std::FILE* f = openForAppend(dir.file("new.log"), problem);
    ASSERT_NE(f, nullptr) << problem;
    std::fputs("line\n", f);
    EXPECT_EQ(std::fclose(f), 0);
    EXPECT_EQ(std::filesystem::file_size(dir.file("new.log")), 5u);
}

TEST(GuardMessage, NamesWhatTheFileIsOrWhyItCouldNotBeRead) {
    EXPECT_EQ(guardMessage("tile", "/x/t.exr", "is a FIFO or pipe, not a regular file"),
              "tile '/x/t.exr' is a FIFO or pipe, not a regular file");
    EXPECT_EQ(guardMessage("tile", "/x/t.exr", "no such file"), "cannot read tile '/x/t.exr': no such file");
    EXPECT_EQ(guardMessage("log file", "/x/l", "Permission denied", "write"),
              "cannot write log file '/x/l': Permission denied");
}

TEST(ShownPath, EscapesControlBytesAndShortensLongPaths) {
    EXPECT_EQ(shownPath("/a/b.exr"), "/a/b.exr");
    EXPECT_EQ(shownPath("a\nb\x01"), "a\\x0ab\\x01");
    const std::string longPath = "/" + std::string(5000, 'd') + "/end.exr";
    const std::string shown = shownPath(longPath);
    EXPECT_LT(shown.size(), 260u);
    EXPECT_EQ(shown.substr(0, 100), longPath.substr(0, 100));
    EXPECT_EQ(shown.substr(shown.size() - 100), longPath.substr(longPath.size() - 100));
    EXPECT_NE(shown.find("[... " + std::to_string(longPath.size() - 200) + " bytes ...]"), std::string::npos);
}

}  // namespace
}  // namespace vdbmarch
