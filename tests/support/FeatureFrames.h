#pragma once
/// @file FeatureFrames.h
/// The consistency tests' rig: a scene with every feature on (smoke lit by a directional
/// light and a point light inside or beside it, emission and a blackbody colour, a
/// background) and everything a render gives back that a pixel is made of — the film
/// (beauty and layers) and every deep band — as bytes, so that two renders (two
/// traversals, thread counts, field types) can be required to be the same bits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "support/TestVolumes.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch::test {

/// @brief The feature scene's fire beside its smoke: a flame in the lower half of a ±1.1
/// blob (voxel 0.04, reaching below it) and its temperature, each over that transform.
inline openvdb::GridPtrVec featureFire() {
    const openvdb::Vec3d lo(-0.8, -1.3, -0.8), hi(0.8, 0.1, 0.8);
    auto flame = sampleFunction(openvdb::math::Transform::createLinearTransform(0.04), lo, hi, [](const openvdb::Vec3d& p) {
        const double r2 = p.x() * p.x() + (p.y() + 0.6) * (p.y() + 0.6) + p.z() * p.z();
        return float(r2 < 0.49 ? 2.0 * (0.49 - r2) : 0.0);
    });
    flame->setName("flame");
    auto temperature = sampleFunction(openvdb::math::Transform::createLinearTransform(0.04), lo, hi,
                                      [](const openvdb::Vec3d& p) { return float(1.2 - 0.8 * p.y()); });
    temperature->setName("temperature");
    return {flame, temperature};
}

/// @brief The feature scene, for a medium around the origin about 2 units across.
inline RenderSettings featureScene(bool pointInside) {
    RenderSettings s;
    s.camera.eye = Vec3(0.5, 0.4, 3.4);
    s.camera.lookat = Vec3(0, -0.2, 0);
    s.camera.width = 36;
    s.camera.height = 28;
    s.medium.sigma_s = Rgb(3.0, 3.5, 4.0);
    s.medium.sigma_a = Rgb(0.6, 0.5, 0.4);
    s.medium.g = 0.3;
    s.medium.emission_scale = 2.0;
    s.medium.temperature_scale = 1000;
    s.lights = {DirectionalLightSpec{normalize(Vec3(0.3, 0.8, 0.52)), Rgb(2.0)}};
    PointLightSpec point;
    point.position = pointInside ? Vec3(0.1, 0.05, -0.1) : Vec3(-1.6, 0.9, 0.8);
    point.intensity = Rgb(3.0, 2.0, 1.0);
    s.lights.push_back(point);
    s.background = Rgb(0.02, 0.03, 0.05);
    s.render.spp = 2;
    return s;
}

/// Everything a render hands back that a pixel is made of, as bytes.
struct Frame {
    std::vector<float> film;
    std::vector<std::uint32_t> counts;
    std::vector<DeepSample> samples;
    double peak = 0;  ///< the beauty's largest red value: the image is not black
};

template <class T>
bool sameBytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || !std::memcmp(a.data(), b.data(), a.size() * sizeof(T)));
}

inline ::testing::AssertionResult sameBits(const Frame& a, const Frame& b) {
    if (!sameBytes(a.film, b.film)) return ::testing::AssertionFailure() << "the film (beauty or a layer) differs";
    if (a.counts != b.counts) return ::testing::AssertionFailure() << "deep sample counts differ";
    if (!sameBytes(a.samples, b.samples)) return ::testing::AssertionFailure() << "deep samples differ";
    return ::testing::AssertionSuccess();
}

/// Which sink (film/StepSinks.h) a render's steps go to.
enum class Sink { Beauty, Layers, Deep, LayersDeep };

/// @brief Renders `fields` with `threads` threads into `sink`: layers are every term and
/// both lights, deep samples of opacity 0.05 at most.
inline Frame renderFrame(const FieldSet& fields, RenderSettings s, Sink sink, int threads) {
    RenderOptions o;
    o.threads = threads;
    Frame f;
    if (sink == Sink::Layers || sink == Sink::LayersDeep) {
        o.layers.scatter = o.layers.emission = o.layers.background = o.layers.transmittance = o.layers.z = true;
        o.layers.lights = {0, 1};
    }
    if (sink == Sink::Deep || sink == Sink::LayersDeep) {
        o.deep = [&](const DeepBand& band) {
            f.counts.insert(f.counts.end(), band.counts.begin(), band.counts.end());
            f.samples.insert(f.samples.end(), band.samples.begin(), band.samples.end());
        };
        o.deepOpacity = 0.05;
    }
    const RenderOutput out = renderImage(s, fields, o);
    f.film = out.image.values;
    for (int j = 0; j < out.image.height; ++j)
        for (int i = 0; i < out.image.width; ++i) f.peak = std::max(f.peak, double(out.image.pixel(i, j)[0]));
    return f;
}

}  // namespace vdbmarch::test
