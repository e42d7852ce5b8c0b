#pragma once
/// @file SharedData.h
/// Tests of the real files in ../shared/data/vdb: on a user's clone without that folder
/// they skip (ctest names each skipped case); where CI runs ($CI=true) a missing file
/// fails the test, so the real-file cases can never drop out silently.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

namespace vdbmarch::test {

inline bool onCi() {
    const char* ci = std::getenv("CI");
    return ci && std::strcmp(ci, "true") == 0;
}

}  // namespace vdbmarch::test

/// Use as `if (!exists(path)) VDBMARCH_SKIP_WITHOUT_SHARED() << "not found: " << path;`
/// (a skip, or on CI a fatal failure, carrying the streamed message either way).
#define VDBMARCH_SKIP_WITHOUT_SHARED()                                                                       \
    return ::testing::internal::AssertHelper(                                                                \
               ::vdbmarch::test::onCi() ? ::testing::TestPartResult::kFatalFailure                          \
                                        : ::testing::TestPartResult::kSkip,                                 \
               __FILE__, __LINE__,                                                                           \
               ::vdbmarch::test::onCi() ? "CI=true: the shared data must be present" : "shared data missing") = \
        ::testing::Message()
