#pragma once
/// @file FrameList.h
/// `--frames` and the scene's `frames`: `1001-1240`, `1001-1240x4`, `1,5,9-12`.
#include <string>
#include <vector>

namespace vdbmarch {

/// Most frames one run takes: a typo such as 1-999999999 is refused, not queued.
inline constexpr std::size_t kMaxFrames = 1000000;

/// @brief Parses comma-separated items, each `F`, `A-B` (A ≤ B) or `A-BxS` (every S-th
/// frame from A, S ≥ 1), frames in [0, kMaxFrame]. The frames keep the order given; a
/// frame named twice renders once, where it first appears. Errors are usageErrors naming
/// `what` and the item.
std::vector<int> parseFrameList(const std::string& text, const std::string& what);

/// @brief The frames between the first and last of `present` (ascending, unique) that it
/// lacks, as ranges:
/// "1003-1004, 1010"; empty when none is missing.
std::string describeGaps(const std::vector<int>& present);

/// @brief `frames` in their order as parseFrameList text, runs of +1 as ranges:
/// {1001, 1002, 1003, 1007} -> "1001-1003,1007".
std::string frameListText(const std::vector<int>& frames);

/// @brief Frames as compact ranges, "1001-1003, 1007".
std::string describeFrames(std::vector<int> frames);

}  // namespace vdbmarch
