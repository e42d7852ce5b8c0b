#pragma once
/// @file ClosestName.h
/// "Did you mean": the known name closest to a mistyped one, by a case-insensitive edit
/// distance in which a neighbouring key on a QWERTY keyboard costs a little less (so
/// "sigma_x" suggests "sigma_s", x being next to s, rather than "sigma_a").
#include <cstddef>
#include <string>
#include <vector>

namespace vdbmarch {

/// @brief The known name closest to `name` (ties toward neighbouring keys); `known` must
/// not be empty.
std::string closestName(const std::string& name, const std::vector<std::string>& known);

/// @brief closestName when it is at most `maxEdits` edits away, else "" (no suggestion is
/// better than a far-fetched one).
std::string closeName(const std::string& name, const std::vector<std::string>& known, std::size_t maxEdits = 2);

}  // namespace vdbmarch
