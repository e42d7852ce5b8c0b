#include "vdbmarch/engine/film/DeepPixel.h"

#include <algorithm>
#include <cmath>

#include "vdbmarch/engine/film/Layers.h"

namespace vdbmarch {
namespace {

/// Below this, what lies behind cannot show in a float: later light joins the last sample.
constexpr double kOpaqueFront = 1e-30;

/// The fraction f ∈ [0, 1] of a segment's transmittance ratio r passed: T0·r^f, and the
/// share of its L passed, (1 − r^f) / (1 − r) (f where nothing is absorbed).
void passed(const DeepSegment& s, double f, Rgb& T, Rgb& g) {
    for (int c = 0; c < 3; ++c) {
        const double r = s.T0[c] > 0 ? s.T1[c] / s.T0[c] : 1.0;
        const double rf = f >= 1 ? r : std::pow(r, f);
        T[c] = f >= 1 ? s.T1[c] : s.T0[c] * rf;
        g[c] = f >= 1 ? 1.0 : (r < 1 - 1e-12 ? (1 - rf) / (1 - r) : f);
    }
}

}  // namespace

void DeepPixel::begin(double maxOpacity) {
    mMaxOpacity = maxOpacity;
    mSegments.clear();
    mStratumOf.clear();
    mStrata = 0;
}

void DeepPixel::addStratum(const std::vector<DeepSegment>& segments) {
    for (const DeepSegment& s : segments) {
        mSegments.push_back(s);
        mStratumOf.push_back(std::uint32_t(mStrata));
    }
    ++mStrata;
}

std::uint32_t DeepPixel::finish(const Rgb& background, std::vector<DeepSample>& out) {
    mOut = &out;
    mFirst = out.size();
    mOpen = false;
    mFront = mLastFront = 1;
    if (mStrata == 1) {
        // One stratum: its segments are the pieces already, in order (no sort, no split).
        for (const DeepSegment& s : mSegments) interval(s.z0, s.z1, s.T0, s.T1, s.L);
        return finishSamples(background, out);
    }
    mEvents.clear();
    for (std::uint32_t i = 0; i < mSegments.size(); ++i) {
        mEvents.push_back({mSegments[i].z0, int(mStratumOf[i]), i, true});
        mEvents.push_back({mSegments[i].z1, int(mStratumOf[i]), i, false});
    }
    // Ends before starts at one depth: a stratum has one open segment at a time.
    std::sort(mEvents.begin(), mEvents.end(), [](const Event& a, const Event& b) {
        return a.z < b.z || (a.z == b.z && !a.start && b.start);
    });
    const double n = std::max(mStrata, 1);
    mActive.clear();
    mLastT.assign(std::size_t(std::max(mStrata, 1)), Rgb(1.0));
    Rgb sumT(n);  // Σ over strata of T at the current depth
    double prev = mEvents.empty() ? 0 : mEvents.front().z;
    for (std::size_t i = 0; i < mEvents.size();) {
        const double b = mEvents[i].z;
        if (b > prev && !mActive.empty()) {
            Rgb dL(0.0), dT(0.0);
            for (Active& a : mActive) {
                const DeepSegment& s = mSegments[a.segment];
                const double f = std::clamp((b - s.z0) / (s.z1 - s.z0), 0.0, 1.0);
                Rgb T, g;
                passed(s, f, T, g);
                dL += s.L * (g - a.g);
                dT += T - a.T;
                a.T = T;
                a.g = g;
                mLastT[std::size_t(a.stratum)] = T;
            }
            const Rgb Ta = sumT / n;
            sumT += dT;
            interval(prev, b, Ta, sumT / n, dL / n);
        } else if (b > prev) {
            close();  // no stratum has medium here: a gap
        }
        for (; i < mEvents.size() && mEvents[i].z == b; ++i) {
            const Event& e = mEvents[i];
            const DeepSegment& s = mSegments[e.segment];
            Rgb& last = mLastT[std::size_t(e.stratum)];
            if (e.start) {
                sumT += s.T0 - last;
                last = s.T0;
                mActive.push_back({e.stratum, e.segment, s.T0, Rgb(0.0)});
            } else {
                sumT += s.T1 - last;
                last = s.T1;
                mActive.erase(std::find_if(mActive.begin(), mActive.end(),
                                           [&](const Active& a) { return a.stratum == e.stratum; }));
            }
        }
        prev = b;
    }
    return finishSamples(background, out);
}

std::uint32_t DeepPixel::finishSamples(const Rgb& background, std::vector<DeepSample>& out) {
    close();
    coarsen(out, mFirst);
    if (maxComponent(background) > 0) {
        if (mFront > kOpaqueFront || out.size() == mFirst) {
            const Rgb c = background / std::max(mFront, kOpaqueFront);
            out.push_back({kEmptyZ, kEmptyZ, 1.0f, float(c.x), float(c.y), float(c.z)});
        } else {
            // Π(1 − A) in front is below what a float can divide by (a strongly chromatic
            // σ drives the mean-based A to 1 while a channel still lets light through):
            // the background joins the last sample, like late light does in close().
            addToLast(background);
        }
    }
    return std::uint32_t(out.size() - mFirst);
}

void DeepPixel::interval(double a, double b, const Rgb& Ta, const Rgb& Tb, const Rgb& dL) {
    if (mOpen && mZ1 == a && DeepSegmenter::opacity(mT0, Tb) <= mMaxOpacity) {
        mZ1 = b;
        mT1 = Tb;
        mL += dL;
        return;
    }
    close();
    mOpen = true;
    mZ0 = a;
    mZ1 = b;
    mT0 = Ta;
    mT1 = Tb;
    mL = dL;
}

void DeepPixel::close() {
    if (!mOpen) return;
    mOpen = false;
    if (mFront <= kOpaqueFront && mOut->size() > mFirst) {
        // Π(1 − A) in front is too small to divide by in float: keep the light
        // (flattening must give the pixel's L) in the last sample, in front of it.
        addToLast(mL);
        return;
    }
    const double A = std::clamp(DeepSegmenter::opacity(mT0, mT1), 0.0, 1.0);
    const Rgb c = mL / mFront;
    mOut->push_back({float(mZ0), float(mZ1), float(A), float(c.x), float(c.y), float(c.z)});
    mLastFront = mFront;
    mFront *= 1 - A;
    // Merged as they come, so that a pixel never holds more than twice the cap.
    if (mOut->size() - mFirst >= 2 * std::size_t(kMaxDeepSamples)) coarsen(*mOut, mFirst);
}

void DeepPixel::addToLast(const Rgb& light) {
    DeepSample& last = mOut->back();
    last.r += float(light.x / mLastFront);
    last.g += float(light.y / mLastFront);
    last.b += float(light.z / mLastFront);
}

/// Pairs of neighbours merged until the pixel fits kMaxDeepSamples (one kept for the
/// background): A = A₁ + A₂ − A₁A₂ and C = C₁ + (1 − A₁)·C₂, the pair's own flattening,
/// in double (1 − (1 − A₁)(1 − A₂) in float would lose a thin sample's opacity), so that
/// the pixel flattens as before.
void DeepPixel::coarsen(std::vector<DeepSample>& out, std::size_t first) {
    while (out.size() - first > kMaxDeepSamples - 1) {
        std::size_t w = first;
        for (std::size_t i = first; i < out.size(); i += 2, ++w) {
            DeepSample m = out[i];
            if (i + 1 < out.size()) {
                const DeepSample& b = out[i + 1];
                const double a1 = m.a, a2 = b.a, keep = 1.0 - a1;
                m.zBack = b.zBack;
                m.r = float(double(m.r) + keep * double(b.r));
                m.g = float(double(m.g) + keep * double(b.g));
                m.b = float(double(m.b) + keep * double(b.b));
                m.a = float(a1 + a2 - a1 * a2);
            }
            out[w] = m;
        }
        out.resize(w);
    }
}

}  // namespace vdbmarch
