#pragma once
/// @file SharedData.h
/// Tests of the real files in ../shared/data/vdb: on a user's clone without that folder
/// they skip (ctest names each skipped case); where CI runs ($CI=true) a missing file
/// fails the test, so the real-file cases can never drop out silently.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace vdbmarch::test {

inline bool onCi() {
    const char* ci = std::getenv("CI");
    return ci && std::strcmp(ci, "true") == 0;
}

/// @brief The .vdb files of ../shared/data/vdb by name, sorted; none without the folder.
inline std::vector<std::string> sharedVdbNames() {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(VDBMARCH_SHARED_VDB_DIR, ec))
        if (e.path().extension() == ".vdb") names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

/// @brief Whether the test's list of real files is the folder's: every shared .vdb is one
/// the test uses or one it leaves out for a stated reason, and each name it gives is in
/// the folder. A file added to ../shared/data/vdb then fails the test, naming it, until
/// the test says what it does with it, instead of dropping out silently.
inline ::testing::AssertionResult accountsForEverySharedFile(const std::vector<std::string>& used,
                                                              const std::map<std::string, std::string>& leftOut) {
    const std::vector<std::string> names = sharedVdbNames();
    for (const std::string& n : names)
        if (std::find(used.begin(), used.end(), n) == used.end() && !leftOut.count(n))
            return ::testing::AssertionFailure() << "the shared file " << n << " is neither used nor left out with a reason";
    for (const std::string& n : used)
        if (std::find(names.begin(), names.end(), n) == names.end())
            return ::testing::AssertionFailure() << "the test uses " << n << ", which is not in the shared folder";
    for (const auto& [n, why] : leftOut)
        if (std::find(names.begin(), names.end(), n) == names.end())
            return ::testing::AssertionFailure() << "the test leaves out " << n << " (" << why << "), which is not there";
    return ::testing::AssertionSuccess();
}

/// The shared files no fog render can use, and why (the tests of real fog renders).
inline const std::map<std::string, std::string>& sharedFilesWithoutFog() {
    static const std::map<std::string, std::string> files = {
        {"crafted_oiio_bad_bbox_bomb_lib13.vdb", "a crafted file the loader refuses"},
        {"houdini16.5_Cd_vec3s_nonzero_background.vdb", "a colour grid only"},
        {"houdini18.5_velocity_vec3s_dense.vdb", "a velocity grid only"},
        {"openvdb_sample_cube_levelset_lib1.1.vdb", "a level set"},
        {"zeno_levelset_sphere_unnamed_grid.vdb", "a level set"},
    };
    return files;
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
