#pragma once
/// @file OutputTestSupport.h
/// Scratch folders and environment overrides for the output tests.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace vdbmarch::test {

/// @brief A fresh folder under gtest's TempDir, removed with everything in it.
class ScratchDir {
public:
    ScratchDir() {
        std::string pattern = ::testing::TempDir() + "vdbmarch-output-XXXXXX";
        if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed: " + pattern);
        mPath = pattern;
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::permissions(mPath, std::filesystem::perms::owner_all, ec);
        std::filesystem::remove_all(mPath, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;

    std::string path() const { return mPath.string(); }
    std::string file(const std::string& name) const { return (mPath / name).string(); }
    std::vector<std::string> entries() const {
        std::vector<std::string> names;
        for (const auto& e : std::filesystem::directory_iterator(mPath)) {
            names.push_back(e.path().filename().string());
        }
        return names;
    }

private:
    std::filesystem::path mPath;
};

/// @brief Sets (or, with nullopt, unsets) an environment variable for one scope.
class ScopedEnv {
public:
    ScopedEnv(const char* name, std::optional<std::string> value) : mName(name) {
        if (const char* old = std::getenv(name)) mOld = old;
        if (value) ::setenv(name, value->c_str(), 1);
        else ::unsetenv(name);
    }
    ~ScopedEnv() {
        if (mOld) ::setenv(mName.c_str(), mOld->c_str(), 1);
        else ::unsetenv(mName.c_str());
    }
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
    std::string mName;
    std::optional<std::string> mOld;
};

inline void writeText(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

inline std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

}  // namespace vdbmarch::test
