#pragma once
/// @file FramePattern.h
/// A path naming one file per frame: `pyro.####.vdb`, `pyro.%04d.vdb` or `pyro.$F4.vdb`.
/// The conventions of Houdini, Nuke and Blender, so an artist's cache is named as it
/// already is; see docs/pipeline.md.
#include <string>
#include <vector>

namespace vdbmarch {

/// Frames are integers in [0, kMaxFrame]: nine digits, as far as farm tools count.
inline constexpr int kMaxFrame = 999999999;

class FramePattern {
public:
    /// @brief Finds the frame field in `path`: a run of N `#` in the file name (padded to N
    /// digits; a `#` in a folder name is literal), `%d` or `%0Nd`, `$F` or `$FN` (not `$F`
    /// followed by a letter or `_`, another variable). A path without a field is literal. More than one field is a usageError naming `what`
    /// (e.g. "-o"), since the frames they would hold could disagree.
    static FramePattern parse(const std::string& path, const std::string& what);

    bool hasField() const { return mFieldLength > 0; }
    const std::string& text() const { return mText; }

    /// @brief The path of `frame`: the field replaced by the frame, zero-padded to the
    /// field's width (wider frames keep all digits). A literal path is returned as is.
    std::string at(int frame) const;

    /// @brief The frame `path` holds if it is this pattern's path for that frame (its
    /// digits exactly as at() writes them), else -1.
    int match(const std::string& path) const;

    /// @brief The frames whose files exist, ascending, found by listing the folder of the
    /// file name (the field must be in the file name, else a usageError naming `what`).
    std::vector<int> framesOnDisk(const std::string& what) const;

private:
    std::string mText;
    std::size_t mFieldAt = 0, mFieldLength = 0;  ///< where the field is in mText
    int mPad = 0;                                ///< digits to pad to, 0 = none
};

}  // namespace vdbmarch
