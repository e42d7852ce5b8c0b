#pragma once
/// @file DeepPixel.h
/// model.md §9's deep samples of one pixel: its strata's segments (DeepSegments.h) merged
/// into one front-to-back list. Where strata overlap in depth, each segment is split at
/// the others' edges by OpenEXR's rule for volumetric samples ("Interpreting Deep
/// Pixels": opacity as 1 − (1 − α)^f over a fraction f, colour in proportion to
/// opacity), the pieces are averaged over the strata, and the result is regrouped under
/// the same deep-opacity rule. Colours are stored divided by Π(1 − A_j) of the samples in
/// front, so that front-to-back flattening gives back the pixel's mean L exactly (to
/// float rounding) whatever the grouping, and 1 − mean T as alpha where σ is grey.
#include <cstdint>
#include <vector>

#include "vdbmarch/core/Vec3.h"
#include "vdbmarch/engine/film/DeepSegments.h"

namespace vdbmarch {

/// One deep sample as the deep EXR stores it (model.md §9).
struct DeepSample {
    float z, zBack;  ///< distances along the camera ray; both the largest float for the background
    float a;         ///< 1 − mean_rgb(T_end / T_start)
    float r, g, b;   ///< premultiplied: the sample's share of L over Π(1 − A) in front of it
};

/// At most this many samples a pixel: past it, neighbours are merged pairwise (exact for
/// flattening), so that the deep buffer can be budgeted before a render. A ray that goes
/// from clear to the default early termination (T = 10⁻⁴) in steps of deep_opacity 0.02
/// makes ln(10⁴) / −ln(0.98) ≈ 456.
inline constexpr std::uint32_t kMaxDeepSamples = 512;

/// deep_opacity's default (model.md §9): the most opacity one deep sample gathers.
inline constexpr double kDefaultDeepOpacity = 0.02;

class DeepPixel {
public:
    /// @brief A new pixel; segments stop growing past maxOpacity (deep_opacity).
    void begin(double maxOpacity);
    /// @brief One stratum's segments, in ray order.
    void addStratum(const std::vector<DeepSegment>& segments);
    /// @brief The merged samples of the strata added, appended to `out`, plus one at the
    /// largest float holding `background` (the pixel's mean T·background) when it is not
    /// black. Returns how many it appended.
    std::uint32_t finish(const Rgb& background, std::vector<DeepSample>& out);

private:
    struct Event {
        double z;
        int stratum;
        std::uint32_t segment;
        bool start;
    };
    struct Active {
        int stratum;
        std::uint32_t segment;
        Rgb T;  // the stratum's transmittance at the last edge
        Rgb g;  // share of the segment's L already passed, per channel
    };
    void interval(double a, double b, const Rgb& Ta, const Rgb& Tb, const Rgb& dL);
    void close();
    void addToLast(const Rgb& light);
    std::uint32_t finishSamples(const Rgb& background, std::vector<DeepSample>& out);
    void coarsen(std::vector<DeepSample>& out, std::size_t first);

    double mMaxOpacity = kDefaultDeepOpacity;
    std::vector<DeepSegment> mSegments;
    std::vector<std::uint32_t> mStratumOf;
    int mStrata = 0;
    std::vector<Event> mEvents;
    std::vector<Active> mActive;
    std::vector<Rgb> mLastT;
    // The sample being grown, and the samples already made for this pixel.
    bool mOpen = false;
    double mZ0 = 0, mZ1 = 0;
    Rgb mT0, mT1, mL;
    double mFront = 1, mLastFront = 1;
    std::vector<DeepSample>* mOut = nullptr;
    std::size_t mFirst = 0;
};

}  // namespace vdbmarch
