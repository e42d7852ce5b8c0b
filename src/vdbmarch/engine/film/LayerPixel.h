#pragma once
/// @file LayerPixel.h
/// model.md §9's layers of one pixel: its samples' terms summed in double like the
/// beauty, then written into the film's layer channels, found by name once per frame.
/// RGB layers are means over the samples; Z is their nearest (the closest surface any of
/// the pixel's rays reached), the largest float where none did.
#include <algorithm>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "vdbmarch/engine/film/Image.h"
#include "vdbmarch/engine/film/Layers.h"
#include "vdbmarch/engine/film/RayLayers.h"

namespace vdbmarch {

/// A layer's ".R", ".G", ".B" are consecutive channels of the film (LayerRequest::channels()).
class LayerPixel {
public:
    LayerPixel(const LayerRequest& request, const Image& image, const Rgb& background)
        : mLights(request.lights), mBackground(background), mLightSum(3 * request.lights.size()) {
        const auto rgb = [&](const std::string& layer) { return image.channelIndex(layer + ".R"); };
        mScatter = rgb("scatter");
        for (const int l : mLights) mLightChannel.push_back(rgb("light" + std::to_string(l)));
        mEmission = rgb("emission");
        mBackgroundChannel = rgb("background");
        mTransmittance = rgb("transmittance");
        mZ = image.channelIndex("Z");
        mActive = request.any();
    }

    bool active() const { return mActive; }

    void begin() {
        std::fill(mLightSum.begin(), mLightSum.end(), 0.0);
        for (int c = 0; c < 3; ++c) mScatterSum[c] = mEmissionSum[c] = mBackgroundSum[c] = mTSum[c] = 0;
        mZMin = std::numeric_limits<double>::infinity();
    }

    /// @brief One sample: its terms (meaningful only where the marcher split them) and T(0,∞).
    void add(const RayLayers& r, const Rgb& T) {
        for (std::size_t k = 0; k < mLights.size(); ++k)
            for (int c = 0; c < 3; ++c) mLightSum[3 * k + std::size_t(c)] += r.light[std::size_t(mLights[k])][c];
        for (int c = 0; c < 3; ++c) {
            mScatterSum[c] += r.scatter[c];
            mEmissionSum[c] += r.emission[c];
            mBackgroundSum[c] += T[c] * mBackground[c];
            mTSum[c] += T[c];
        }
        mZMin = std::min(mZMin, r.z);
    }

    /// @brief The pixel's layers into `out`, a film pixel, from `samples` samples.
    void write(float* out, int samples) const {
        const auto put = [&](int channel, const double* sum) {
            if (channel < 0) return;
            for (int c = 0; c < 3; ++c) out[channel + c] = static_cast<float>(sum[c] / samples);
        };
        put(mScatter, mScatterSum);
        for (std::size_t k = 0; k < mLights.size(); ++k) put(mLightChannel[k], &mLightSum[3 * k]);
        put(mEmission, mEmissionSum);
        put(mBackgroundChannel, mBackgroundSum);
        put(mTransmittance, mTSum);
        if (mZ >= 0) out[mZ] = mZMin < double(kEmptyZ) ? static_cast<float>(mZMin) : kEmptyZ;
    }

private:
    std::vector<int> mLights;
    Rgb mBackground;
    std::vector<int> mLightChannel;
    int mScatter = -1, mEmission = -1, mBackgroundChannel = -1, mTransmittance = -1, mZ = -1;
    bool mActive = false;
    std::vector<double> mLightSum;
    double mScatterSum[3] = {}, mEmissionSum[3] = {}, mBackgroundSum[3] = {}, mTSum[3] = {};
    double mZMin = std::numeric_limits<double>::infinity();
};

}  // namespace vdbmarch
