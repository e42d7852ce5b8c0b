#pragma once
/// @file ScopedBudget.h
/// VDBMARCH_MEMORY_BUDGET set for one scope and restored however the scope ends.
#include <cstdlib>
#include <string>

#include "vdbmarch/core/MemoryBudget.h"

namespace vdbmarch::test {

class ScopedBudget {
public:
    /// @brief Sets the budget to `value` (MemoryBudget.h's syntax, e.g. "4K", "1M").
    explicit ScopedBudget(const char* value) {
        if (const char* before = std::getenv(kMemoryBudgetEnv)) mSaved = before;
        mHad = std::getenv(kMemoryBudgetEnv) != nullptr;
        ::setenv(kMemoryBudgetEnv, value, 1);
    }
    ~ScopedBudget() { mHad ? ::setenv(kMemoryBudgetEnv, mSaved.c_str(), 1) : ::unsetenv(kMemoryBudgetEnv); }
    ScopedBudget(const ScopedBudget&) = delete;
    ScopedBudget& operator=(const ScopedBudget&) = delete;

private:
    bool mHad = false;
    std::string mSaved;
};

}  // namespace vdbmarch::test
