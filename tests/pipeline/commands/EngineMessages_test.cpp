// The engine's refusals, worded in the user's terms: the flag they gave, the file and
// grid they named, and the engine's own detail kept whole.
#include <gtest/gtest.h>

#include <string>

#include "vdbmarch/pipeline/commands/EngineMessages.h"

namespace vdbmarch {
namespace {

Scene namedScene() {
    Scene s;
    s.vdb = "cloud.vdb";
    s.grid = "density";
    return s;
}

std::string worded(EngineProblem problem, ErrorKind kind = ErrorKind::Usage) {
    try {
        inUserTerms(namedScene(), [&] { throw EngineError(kind, problem, "DETAIL"); });
    } catch (const EngineError&) {
        ADD_FAILURE() << "an EngineError left inUserTerms";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), kind);
        return e.what();
    }
    ADD_FAILURE() << "nothing was thrown";
    return {};
}

TEST(EngineMessages, EachProblemNamesWhatTheUserGave) {
    struct Case {
        EngineProblem problem;
        const char* expected;
    };
    for (const Case& c : {Case{EngineProblem::LightCacheWithoutExact,
                               "--light-cache on: DETAIL; use --shadow-estimator exact or --light-cache off"},
                          Case{EngineProblem::LightCacheOverBudget, "--light-cache: DETAIL"},
                          Case{EngineProblem::DenseCopyOverBudget, "--traversal dda: DETAIL"},
                          Case{EngineProblem::CropOutsideFrame, "--crop DETAIL"},
                          Case{EngineProblem::TilesOverRows, "--tile DETAIL"}}) {
        EXPECT_EQ(worded(c.problem), c.expected);
    }
    EXPECT_EQ(worded(EngineProblem::GridIndexRange, ErrorKind::Input),
              "cloud.vdb: grid 'density': DETAIL; such a grid cannot be rendered");
}

TEST(EngineMessages, OtherErrorsAndResultsPassThrough) {
    EXPECT_EQ(inUserTerms(namedScene(), [] { return 7; }), 7);
    try {
        inUserTerms(namedScene(), []() -> int { throw Error(ErrorKind::Output, "disk full"); });
        ADD_FAILURE() << "nothing was thrown";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Output);
        EXPECT_STREQ(e.what(), "disk full");
    }
}

}  // namespace
}  // namespace vdbmarch
