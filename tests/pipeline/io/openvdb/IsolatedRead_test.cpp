/// @file IsolatedRead_test.cpp
/// The isolated reader (volume/IsolatedRead.cpp): a result and an Error cross from the
/// child unchanged; a crash, an abort, a runaway loop, a runaway allocation or another
/// exception in the child ends as one Input error naming the file, in bounded time, and
/// the parent carries on; a stalled child is tried once more; forks after parallel work
/// never hang. The loader and `info` go through it (see cli tests).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <tbb/parallel_for.h>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/openvdb/IsolatedRead.h"

namespace {

using namespace vdbmarch;

ReadLimits quick() {
    ReadLimits l;
    l.cpuSeconds = 2;
    l.wallSeconds = 3;
    l.memoryBytes = std::uint64_t(512) << 20;
    return l;
}

Error failure(const std::function<std::string()>& work, ReadLimits limits = quick()) {
    try {
        runIsolated("f.vdb", limits, work);
    } catch (const Error& e) {
        return e;
    }
    ADD_FAILURE() << "no error";
    return Error(ErrorKind::Other, "");
}

bool oneLine(const std::string& s) { return !s.empty() && s.find('\n') == std::string::npos; }

TEST(IsolatedRead, ResultsAndErrorsCrossUnchanged) {
    std::string big(3 << 20, 'x');
    big[12345] = '\0';
    EXPECT_EQ(runIsolated("f.vdb", quick(), [&] { return big; }), big);  // larger than a pipe's buffer
    const Error e = failure([]() -> std::string { throw usageError("usage problem"); });
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_STREQ(e.what(), "usage problem");
    const Error i = failure([]() -> std::string { throw inputError("f.vdb: bad grid"); });
    EXPECT_EQ(i.kind(), ErrorKind::Input);
    EXPECT_STREQ(i.what(), "f.vdb: bad grid");
}

TEST(IsolatedRead, FaultsInTheChildBecomeOneInputError) {
    std::vector<std::pair<std::string, std::function<std::string()>>> faults = {
        {"crashed", []() -> std::string { std::raise(SIGSEGV); return ""; }},
        {"crashed", []() -> std::string { std::abort(); }},
        {"cannot read", []() -> std::string { throw std::runtime_error("library\nmessage"); }},
        {"exit status", []() -> std::string { std::_Exit(9); }},
        {"longer than", []() -> std::string { for (volatile unsigned long i = 0;; i = i + 1) {} }},
        {"CPU", []() -> std::string { for (volatile unsigned long i = 0;; i = i + 1) {} }},
    };
    for (const auto& [expect, work] : faults) {
        SCOPED_TRACE(expect);
        ReadLimits limits = quick();
        if (expect == "CPU") {  // the CPU limit, not the wall clock, must end this one
            limits.cpuSeconds = 1;
            limits.wallSeconds = 7;
        }
        if (expect == "longer than") limits.cpuSeconds = 5;  // the wall clock ends this one
        const auto start = std::chrono::steady_clock::now();
        const Error e = failure(work, limits);
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_TRUE(oneLine(e.what())) << e.what();
        EXPECT_NE(std::string(e.what()).find("f.vdb: "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 8.0);
    }
}

TEST(IsolatedRead, AStalledReaderIsTriedOnceMoreThenNamedAsStalled) {
    // A child blocked without using CPU (a dead network mount; a lock a thread held at the
    // fork) is not evidence against the file: one more try, then an error that says so.
    char dir[] = "/tmp/vdbmarch-stall-XXXXXX";
    ASSERT_NE(::mkdtemp(dir), nullptr);
    const std::string tries = std::string(dir) + "/tries";
    const auto start = std::chrono::steady_clock::now();
    const Error e = failure([&]() -> std::string {
        if (FILE* f = std::fopen(tries.c_str(), "a")) {
            std::fputc('x', f);
            std::fclose(f);
        }
        for (;;) ::pause();
    });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(e.kind(), ErrorKind::Input);
    EXPECT_TRUE(oneLine(e.what())) << e.what();
    EXPECT_NE(std::string(e.what()).find("f.vdb: reading the file stalled"), std::string::npos) << e.what();
    EXPECT_GE(seconds, 2 * quick().wallSeconds - 0.5);
    EXPECT_LT(seconds, 2 * quick().wallSeconds + 3);
    FILE* f = std::fopen(tries.c_str(), "r");
    ASSERT_NE(f, nullptr);
    int n = 0;
    while (std::fgetc(f) == 'x') ++n;
    std::fclose(f);
    EXPECT_EQ(n, 2);
    std::remove(tries.c_str());
    ::rmdir(dir);

    // A reader that stalls once and then answers is a success.
    const std::string once = std::string(dir) + "-once";
    const std::string got = runIsolated("f.vdb", quick(), [&]() -> std::string {
        if (FILE* g = std::fopen(once.c_str(), "r")) {
            std::fclose(g);
            return "answered";
        }
        if (FILE* g = std::fopen(once.c_str(), "w")) std::fclose(g);
        for (;;) ::pause();
    });
    EXPECT_EQ(got, "answered");
    std::remove(once.c_str());
}

TEST(IsolatedRead, ForksRightAfterParallelWorkDoNotHang) {
    // TBB's workers are joined before each fork (IsolatedRead.cpp, quiesceTbb): the child,
    // itself running TBB and allocating, must never inherit a lock a worker was holding.
    for (int round = 0; round < 40; ++round) {
        std::vector<std::string> sink(256);
        tbb::parallel_for(0, 256, [&](int i) { sink[std::size_t(i)] = std::string(std::size_t(64 + i * 13), 'v'); });
        const std::string got = runIsolated("f.vdb", quick(), [] {
            std::vector<std::string> out(64);
            tbb::parallel_for(0, 64, [&](int i) { out[std::size_t(i)] = std::to_string(i); });
            return out[63];
        });
        ASSERT_EQ(got, "63") << "round " << round;
    }
}

#if !defined(__SANITIZE_ADDRESS__)
TEST(IsolatedRead, ARunawayAllocationHitsTheMemoryCap) {
    const Error e = failure([]() -> std::string {
        std::vector<std::vector<char>> hog;
        for (;;) hog.emplace_back(std::size_t(64) << 20, 'x');
    });
    EXPECT_EQ(e.kind(), ErrorKind::Input);
    EXPECT_NE(std::string(e.what()).find("more memory"), std::string::npos) << e.what();
}
#endif

}  // namespace
