#pragma once
/// @file SceneTestSupport.h
#include <string>

#include "vdbmarch/core/Error.h"

namespace vdbmarch::test {

/// @brief The usage error's message, or a marker that the call did not fail as one.
template <class F>
std::string usageMessage(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.kind() == ErrorKind::Usage ? e.what() : std::string("<not a usage error>");
    }
    return "<no error>";
}

}  // namespace vdbmarch::test
