#pragma once
/// @file DeepSegments.h
/// One camera ray's steps grouped front to back into the segments of model.md §9's deep
/// output: a run of consecutive steps that changed L or T, split where the run's own
/// opacity 1 − mean_rgb(T_end / T_start) would exceed the deep opacity. A step k stands
/// for the stretch of ray [edge(k), edge(k + 1)) around its point, edge(k) = origin +
/// (k + u − ½)·h, so that consecutive steps share their edges to the bit; a skipped step
/// (a traversal gap, or one with nothing in it) ends the run, so that a segment covers
/// medium only.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "vdbmarch/core/Vec3.h"

namespace vdbmarch {

struct DeepSegment {
    double z0 = 0, z1 = 0;   ///< distances along the camera ray
    Rgb T0{1.0}, T1{1.0};    ///< transmittance from the eye at z0 and at z1
    Rgb L{0.0};              ///< radiance the segment adds to the pixel (already times T0)
};

class DeepSegmenter {
public:
    /// @brief A new ray, its steps at origin + (k + u)·h; segments stop growing past maxOpacity.
    void begin(double origin, double h, double u, double maxOpacity) {
        mSegments.clear();
        mOrigin = origin;
        mH = h;
        mU = u;
        mMaxOpacity = maxOpacity;
        mLastK = -2;
    }

    /// @brief Step k took T from `before` to `after` and added `dL` to L.
    void add(std::int64_t k, const double before[3], const double after[3], const double dL[3]) {
        const Rgb T0(before[0], before[1], before[2]), T1(after[0], after[1], after[2]), L(dL[0], dL[1], dL[2]);
        if (k == mLastK + 1 && !mSegments.empty()) {
            DeepSegment& s = mSegments.back();
            if (opacity(s.T0, T1) <= mMaxOpacity) {
                s.z1 = edge(k + 1);
                s.T1 = T1;
                s.L += L;
                mLastK = k;
                return;
            }
        }
        mSegments.push_back({std::max(edge(k), 0.0), edge(k + 1), T0, T1, L});
        mLastK = k;
    }

    const std::vector<DeepSegment>& segments() const { return mSegments; }

    /// @brief 1 − mean_rgb(T1 / T0), a channel already dark (T0 = 0) counting as clear.
    static double opacity(const Rgb& T0, const Rgb& T1) {
        double kept = 0;
        for (int c = 0; c < 3; ++c) kept += T0[c] > 0 ? T1[c] / T0[c] : 1.0;
        return 1.0 - kept / 3.0;
    }

private:
    double edge(std::int64_t k) const { return mOrigin + (double(k) + mU - 0.5) * mH; }

    std::vector<DeepSegment> mSegments;
    double mOrigin = 0, mH = 1, mU = 0, mMaxOpacity = 1;  // begin() sets the frame's deep_opacity
    std::int64_t mLastK = -2;
};

}  // namespace vdbmarch
