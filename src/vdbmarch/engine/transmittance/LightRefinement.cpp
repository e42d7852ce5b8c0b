#include "vdbmarch/engine/transmittance/LightRefinement.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <iterator>

#include "vdbmarch/core/ExpNeg.h"

namespace vdbmarch {

namespace {

constexpr int kBrick = kBrickSize;
/// Bricks a level is first tried on under `auto` (run()), evenly spread over those left.
constexpr std::size_t kPilotBricks = 32;

}  // namespace


float SparseLightCache::LightRefinement::Known::at(const Point& p) const {
    const auto it = std::lower_bound(points.begin(), points.end(), p);
    return values[std::size_t(it - points.begin())];
}

SparseLightCache::LightRefinement::LightRefinement(SparseLightCache& cache, std::size_t light, const Settings& settings,
                            const EvaluatorFactory& makeEvaluator, const NearFieldFactory& makeNearField,
                            const Progress& progress, std::uint64_t done, std::uint64_t& planned)
    : mCache(cache), mLight(light), mSettings(settings), mMakeEvaluator(makeEvaluator),
      mMakeNearField(makeNearField), mProgress(progress), mDone(done), mPlanned(planned),
      mSteepTau(cache.mSteep.size()), mSteepTraced(cache.mBricks.size(), 0) {}

template <class F>
void SparseLightCache::LightRefinement::forEachParallel(std::size_t count, F&& eval) {
    const std::uint64_t planned = mPlanned;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 16), [&](const tbb::blocked_range<std::size_t>& r) {
        Evaluator evaluator = mMakeEvaluator();
        std::uint64_t rays = 0;
        for (std::size_t i = r.begin(); i != r.end(); ++i) rays += eval(i, evaluator);
        const std::uint64_t now = mDone += rays;
        if (mProgress) mProgress(now, planned);
    });
}

bool SparseLightCache::LightRefinement::accepted(double interp, double exact) const {
    auto transmittance = [&](double tau) { return expNeg(mSettings.sigmaTMax * tau); };
    const double te = transmittance(exact);
    return std::abs(transmittance(interp) - te) <= mSettings.tolerance * std::max(te, mSettings.floorT);
}

auto SparseLightCache::LightRefinement::missingPoints(int shift, const std::vector<std::uint32_t>& set) const
    -> std::vector<Point> {
    // The level's points and, above S = 1, its tests: the whole next finer lattice, whose
    // points become the next level's if the brick fails.
    const int S = 1 << shift, step = shift > 0 ? S / 2 : S, m = kBrick / step + 1;
    std::vector<Point> need;
    need.reserve(set.size() * std::size_t(m) * m * m);
    for (const std::uint32_t a : set) {
        const Brick& b = mCache.mBricks[a];
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < m; ++j)
                for (int k = 0; k < m; ++k) need.push_back({b[0] + i * step, b[1] + j * step, b[2] + k * step});
    }
    std::sort(need.begin(), need.end());
    need.erase(std::unique(need.begin(), need.end()), need.end());
    std::vector<Point> todo;
    std::set_difference(need.begin(), need.end(), mKnown.points.begin(), mKnown.points.end(), std::back_inserter(todo));
    return todo;
}

void SparseLightCache::LightRefinement::trace(const std::vector<Point>& todo) {
    std::vector<float> values(todo.size());
    forEachParallel(todo.size(), [&](std::size_t i, Evaluator& eval) {
        const Point& p = todo[i];
        values[i] = float(eval(Vec3(p[0], p[1], p[2]), mLight));
        return std::uint64_t(1);
    });
    Known merged;
    merged.points.resize(mKnown.points.size() + todo.size());
    merged.values.resize(merged.points.size());
    std::size_t a = 0, b = 0;
    for (std::size_t o = 0; o < merged.points.size(); ++o) {
        const bool fromKnown = b == todo.size() || (a < mKnown.points.size() && mKnown.points[a] < todo[b]);
        merged.points[o] = fromKnown ? mKnown.points[a] : todo[b];
        merged.values[o] = fromKnown ? mKnown.values[a++] : values[b++];
    }
    mKnown = std::move(merged);
}

auto SparseLightCache::LightRefinement::testCoarse(int shift, std::uint32_t brick, const float* g, Evaluator& eval)
    -> Verdict {
    const int S = 1 << shift, n = kBrick / S + 1, step = S / 2, m = kBrick / step + 1;
    const Brick& b = mCache.mBricks[brick];
    Verdict v;
    bool ok = true;
    for (int i = 0; i < m && ok; ++i)
        for (int j = 0; j < m && ok; ++j)
            for (int k = 0; k < m && ok; ++k) {
                if ((i | j | k) % 2 == 0) continue;  // a point of the level itself
                const double exact = mKnown.at({b[0] + i * step, b[1] + j * step, b[2] + k * step});
                ok = accepted(interpolate(g, n, 0.5 * i, 0.5 * j, 0.5 * k), exact);
            }
    const std::size_t first = mCache.mSteepStart[brick], last = mCache.mSteepStart[brick + 1];
    if (ok && first < last && !mSteepTraced[brick]) {
        for (std::size_t c = first; c < last; ++c) {
            const Brick& cell = mCache.mSteep[c];
            mSteepTau[c] = float(eval(Vec3(cell[0] + 0.5, cell[1] + 0.5, cell[2] + 0.5), mLight));
        }
        v.rays += last - first;
        mSteepTraced[brick] = 1;
    }
    const double inv = 1.0 / S;
    for (std::size_t c = first; c < last && ok; ++c) {
        const Brick& cell = mCache.mSteep[c];
        ok = accepted(interpolate(g, n, (cell[0] - b[0] + 0.5) * inv, (cell[1] - b[1] + 0.5) * inv,
                                  (cell[2] - b[2] + 0.5) * inv),
                      mSteepTau[c]);
    }
    v.pass = ok;
    return v;
}

auto SparseLightCache::LightRefinement::testFinest(std::uint32_t brick, const float* g, Evaluator& eval) -> Verdict {
    // Every cell centre against an exact ray, as the lattice alone and with the near
    // field; the near field is also tested at the brick's own lattice points (their exact
    // τ is known), since it does not reproduce them by construction. The steep cells'
    // centres are among these points.
    constexpr int n = kBrick + 1;
    const Brick& b = mCache.mBricks[brick];
    const NearField nearField = mMakeNearField ? mMakeNearField() : NearField{};
    auto withNear = [&](const Vec3& x) {
        Vec3 e;
        const double local = nearField(x, mLight, e);
        return local + interpolate(g, n, e.x - b[0], e.y - b[1], e.z - b[2]);
    };
    Verdict v;
    bool plain = true, near = bool(nearField);
    for (int i = 0; i < kBrick && (plain || near); ++i)
        for (int j = 0; j < kBrick && (plain || near); ++j)
            for (int k = 0; k < kBrick && (plain || near); ++k) {
                const Vec3 c(b[0] + i + 0.5, b[1] + j + 0.5, b[2] + k + 0.5);
                const double exact = eval(c, mLight);
                ++v.rays;
                plain = plain && accepted(interpolate(g, n, i + 0.5, j + 0.5, k + 0.5), exact);
                near = near && accepted(withNear(c), exact);
            }
    near = near && !plain;
    for (int i = 0; i < kBrick && near; ++i)
        for (int j = 0; j < kBrick && near; ++j)
            for (int k = 0; k < kBrick && near; ++k)
                near = accepted(withNear(Vec3(b[0] + i, b[1] + j, b[2] + k)), g[(i * n + j) * n + k]);
    v.near = near;
    v.pass = plain || near;
    return v;
}

bool SparseLightCache::LightRefinement::level(int shift, const std::vector<std::uint32_t>& set,
                                       std::vector<std::uint32_t>& failing) {
    const int S = 1 << shift, n = kBrick / S + 1, cells = n * n * n;
    const std::vector<Point> todo = missingPoints(shift, set);
    const std::uint64_t centreRays = shift == 0 ? set.size() * std::uint64_t(kBrick * kBrick * kBrick) : 0;
    const std::uint64_t levelBytes =
        todo.size() * (sizeof(Point) + sizeof(float)) + set.size() * std::uint64_t(cells) * sizeof(float);
    if (mKnown.bytes() + levelBytes + mCache.mValues.size() * sizeof(float) > mSettings.budgetBytes) return false;
    mPlanned += todo.size() + centreRays;
    for (const std::uint32_t a : set)  // at most: bricks that fail their lattice tests skip them
        if (!mSteepTraced[a] && shift > 0) mPlanned += mCache.mSteepStart[a + 1] - mCache.mSteepStart[a];
    trace(todo);

    // Each brick's grid at S, and whether it passes its tests.
    std::vector<float> grids(set.size() * std::size_t(cells));
    std::vector<Verdict> verdicts(set.size());
    forEachParallel(set.size(), [&](std::size_t a, Evaluator& eval) {
        const Brick& b = mCache.mBricks[set[a]];
        float* g = &grids[a * std::size_t(cells)];
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k)
                    g[(i * n + j) * n + k] = mKnown.at({b[0] + i * S, b[1] + j * S, b[2] + k * S});
        verdicts[a] = shift > 0 ? testCoarse(shift, set[a], g, eval) : testFinest(set[a], g, eval);
        return verdicts[a].rays;
    });

    failing.clear();
    for (std::size_t a = 0; a < set.size(); ++a) {
        if (!verdicts[a].pass) {
            failing.push_back(set[a]);
            continue;
        }
        Record& r = mCache.mRecords[std::size_t(set[a]) * mCache.mLights + mLight];
        r.shift = shift;
        r.near = verdicts[a].near;
        mCache.mStats.nearField += verdicts[a].near ? 1 : 0;
        r.offset = mCache.mValues.size();
        mCache.mValues.insert(mCache.mValues.end(), grids.begin() + std::ptrdiff_t(a * cells),
                              grids.begin() + std::ptrdiff_t((a + 1) * cells));
        ++mCache.mStats.perLevel[3 - shift];
    }
    return true;
}

void SparseLightCache::LightRefinement::run() {
    std::vector<std::uint32_t> active(mCache.mBricks.size());
    for (std::size_t i = 0; i < active.size(); ++i) active[i] = std::uint32_t(i);
    // Under `auto`, a level is worth its rays where the bricks it lets pass save more exact
    // shadow rays than it traces. Pass rates differ by medium and level (a smoke's bricks
    // rarely pass at S = 2 or 1, a cloud's often pass at 1 after failing at 4), so a pilot
    // of evenly spread bricks measures both before the rest commit; a skipped level's
    // points are traced by the next level if it goes ahead. A brick that would not save a
    // level's rays even if it passed (few camera samples: hidden, out of view) is not
    // tried, at this level or the finer ones, which cost more.
    const bool gated = mSettings.gated();
    for (int shift = 3; shift >= 0 && !active.empty(); --shift) {
        std::vector<std::uint32_t> tried, never;
        for (const std::uint32_t a : active)
            (!gated || mSettings.exactRays(a) >= levelCost(shift) ? tried : never).push_back(a);
        std::vector<std::uint32_t> failing, rest, pilot, restFailing, skipped;
        if (!gated || tried.size() <= 2 * kPilotBricks) {
            // Too few for a pilot: a brick goes ahead where it would pay at a pass rate of ½.
            std::vector<std::uint32_t> go;
            for (const std::uint32_t a : tried)
                (!gated || mSettings.exactRays(a) >= 2 * levelCost(shift) ? go : never).push_back(a);
            if (!go.empty() && !level(shift, go, failing)) {
                restFailing = std::move(go);
                shift = -1;  // over budget: no finer level is tried
            }
        } else {
            const std::size_t stride = tried.size() / kPilotBricks;
            for (std::size_t a = 0; a < tried.size(); ++a) (a % stride == 0 ? pilot : rest).push_back(tried[a]);
            const std::uint64_t before = mDone.load();
            const std::size_t passedBefore = mCache.mStats.perLevel[3 - shift];
            if (!level(shift, pilot, failing)) {
                failing = std::move(pilot);
                rest.swap(restFailing);
                shift = -1;
            } else {
                const double cost = double(mDone.load() - before) / double(pilot.size());
                const double passRate =
                    double(mCache.mStats.perLevel[3 - shift] - passedBefore) / double(pilot.size());
                // Where the level does not pay, its bricks skip it and stay for the next.
                std::vector<std::uint32_t> go;
                for (const std::uint32_t a : rest) (passRate * mSettings.exactRays(a) >= cost ? go : skipped).push_back(a);
                if (!go.empty() && !level(shift, go, restFailing)) {
                    restFailing = std::move(go);  // over budget: these go on failing
                    shift = -1;                   // and no finer level is tried
                }
            }
        }
        // Bricks not tried here are not tried finer either; they end with exact rays.
        mCache.mStats.perLevel[4] += never.size();
        std::vector<std::uint32_t> merged;
        std::merge(failing.begin(), failing.end(), restFailing.begin(), restFailing.end(), std::back_inserter(merged));
        active.clear();
        std::merge(merged.begin(), merged.end(), skipped.begin(), skipped.end(), std::back_inserter(active));
    }
    mCache.mStats.perLevel[4] += active.size();  // exact shadow rays there
}

}  // namespace vdbmarch
