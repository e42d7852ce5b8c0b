/// @file IsolatedRead_test.cpp
/// The isolated reader (volume/IsolatedRead.cpp): a result and an Error cross from the
/// child unchanged; a crash, an abort, a runaway loop, a runaway allocation or another
/// exception in the child ends as one Input error naming the file, in bounded time, and
/// the parent carries on. The loader and `info` go through it (see cli tests).
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <string>
#include <vector>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/volume/IsolatedRead.h"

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
        {"longer than", []() -> std::string { for (;;) ::pause(); }},
        {"CPU", []() -> std::string { for (volatile unsigned long i = 0;; i = i + 1) {} }},
    };
    for (const auto& [expect, work] : faults) {
        SCOPED_TRACE(expect);
        ReadLimits limits = quick();
        if (expect == "CPU") {  // the CPU limit, not the wall clock, must end this one
            limits.cpuSeconds = 1;
            limits.wallSeconds = 7;
        }
        const auto start = std::chrono::steady_clock::now();
        const Error e = failure(work, limits);
        EXPECT_EQ(e.kind(), ErrorKind::Input);
        EXPECT_TRUE(oneLine(e.what())) << e.what();
        EXPECT_NE(std::string(e.what()).find("f.vdb: "), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
        EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 8.0);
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
