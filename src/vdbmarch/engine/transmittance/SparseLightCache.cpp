#include "vdbmarch/engine/transmittance/SparseLightCache.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vdbmarch {

namespace {

using Point = std::array<int, 3>;  // an integer lattice point, index space

/// Exact τ at lattice points found so far, sorted by point: every level and test of a
/// brick reads its neighbours' points instead of tracing them again.
struct Known {
    std::vector<Point> points;
    std::vector<float> values;

    float at(const Point& p) const {
        const auto it = std::lower_bound(points.begin(), points.end(), p);
        return values[std::size_t(it - points.begin())];  // callers only ask for known points
    }
    std::uint64_t bytes() const { return points.size() * (sizeof(Point) + sizeof(float)); }
};

constexpr int kBrick = 8;
/// Bricks a level is first tried on under `auto` (below), evenly spread over those left.
constexpr std::size_t kPilotBricks = 32;

std::uint64_t hashBrick(const SparseLightCache::Brick& b) {
    std::uint64_t h = std::uint32_t(b[0] >> 3);
    h = h * 0x9E3779B97F4A7C15ull ^ std::uint32_t(b[1] >> 3);
    h = h * 0x9E3779B97F4A7C15ull ^ std::uint32_t(b[2] >> 3);
    return h ^ (h >> 29);
}

/// Runs `eval(i, evaluator)` for i in [0, count) in parallel, one evaluator per task; each
/// call returns the shadow rays it traced, added to `done` and reported after each range.
template <class F>
void forEachParallel(std::size_t count, const SparseLightCache::EvaluatorFactory& makeEvaluator,
                     const SparseLightCache::Progress& progress, std::atomic<std::uint64_t>& done,
                     std::uint64_t planned, F&& eval) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 16), [&](const tbb::blocked_range<std::size_t>& r) {
        SparseLightCache::Evaluator evaluator = makeEvaluator();
        std::uint64_t rays = 0;
        for (std::size_t i = r.begin(); i != r.end(); ++i) rays += eval(i, evaluator);
        const std::uint64_t now = done += rays;
        if (progress) progress(now, planned);
    });
}

}  // namespace

std::int64_t SparseLightCache::find(const Brick& b) const {
    if (mTable.empty()) return -1;
    const std::size_t mask = mTable.size() - 1;
    for (std::size_t h = hashBrick(b) & mask;; h = (h + 1) & mask) {
        const std::int64_t i = mTable[h];
        if (i < 0 || mBricks[std::size_t(i)] == b) return i;
    }
}

void SparseLightCache::build(std::vector<Brick> bricks, std::size_t lights, const Settings& settings,
                             const EvaluatorFactory& makeEvaluator, const SteepCells& steepCells,
                             const Progress& progress, const NearFieldFactory& makeNearField) {
    mBricks = std::move(bricks);
    mLights = lights;
    mStats = Stats{};
    std::size_t capacity = 16;
    while (capacity < 2 * mBricks.size()) capacity *= 2;
    mTable.assign(capacity, -1);
    for (std::size_t i = 0; i < mBricks.size(); ++i) {
        std::size_t h = hashBrick(mBricks[i]) & (capacity - 1);
        while (mTable[h] >= 0) h = (h + 1) & (capacity - 1);
        mTable[h] = std::int64_t(i);
    }
    mRecords.assign(mBricks.size() * lights, Record{});
    mValues.clear();
    {
        // Per brick in parallel, then concatenated in brick order: the same list for any
        // thread count.
        std::vector<std::vector<Brick>> perBrick(mBricks.size());
        if (steepCells)
            tbb::parallel_for(std::size_t(0), mBricks.size(), [&](std::size_t a) { steepCells(mBricks[a], perBrick[a]); });
        mSteep.clear();
        mSteepStart.assign(mBricks.size() + 1, 0);
        for (std::size_t a = 0; a < mBricks.size(); ++a) {
            mSteepStart[a] = mSteep.size();
            mSteep.insert(mSteep.end(), perBrick[a].begin(), perBrick[a].end());
        }
        mSteepStart[mBricks.size()] = mSteep.size();
    }
    std::uint64_t done = 0, planned = 0;
    for (std::size_t l = 0; l < lights; ++l) buildLight(l, settings, makeEvaluator, makeNearField, progress, done, planned);
    std::vector<Brick>().swap(mSteep);
    std::vector<std::size_t>().swap(mSteepStart);
    mStats.bricks = mBricks.size() * lights;
    mStats.shadowRays = done;
    mStats.bytes = mValues.size() * sizeof(float) + mRecords.size() * sizeof(Record) +
                   mBricks.size() * sizeof(Brick) + mTable.size() * sizeof(std::int64_t);
}

void SparseLightCache::buildLight(std::size_t l, const Settings& settings, const EvaluatorFactory& makeEvaluator,
                                  const NearFieldFactory& makeNearField, const Progress& progress,
                                  std::uint64_t& doneTotal, std::uint64_t& planned) {
    std::vector<std::uint32_t> active(mBricks.size());
    for (std::size_t i = 0; i < active.size(); ++i) active[i] = std::uint32_t(i);
    Known known;
    std::atomic<std::uint64_t> done{doneTotal};
    auto transmittance = [&](double tau) { return std::exp(-settings.sigmaTMax * tau); };
    auto accepted = [&](double interp, double exact) {
        const double te = transmittance(exact);
        return std::abs(transmittance(interp) - te) <= settings.tolerance * std::max(te, settings.floorT);
    };

    // Exact τ at a brick's steep cells' centres, traced the first time the brick passes its
    // lattice tests (most failing bricks never need them) and kept for the finer levels.
    std::vector<float> steepTau(mSteep.size());
    std::vector<std::uint8_t> steepTraced(mBricks.size(), 0);
    // Level `shift` over the bricks `set` (indices into mBricks, sorted): traces what it
    // lacks, stores the bricks that pass and returns those that fail. False: over budget.
    auto level = [&](int shift, const std::vector<std::uint32_t>& set, std::vector<std::uint32_t>& failing) {
        const int S = 1 << shift, n = kBrick / S + 1, cells = n * n * n;
        // The level's points and, above S = 1, its tests: the whole next finer lattice,
        // whose points become the next level's if the brick fails.
        const int step = shift > 0 ? S / 2 : S, m = kBrick / step + 1;
        std::vector<Point> need;
        need.reserve(set.size() * std::size_t(m) * m * m);
        for (const std::uint32_t a : set) {
            const Brick& b = mBricks[a];
            for (int i = 0; i < m; ++i)
                for (int j = 0; j < m; ++j)
                    for (int k = 0; k < m; ++k) need.push_back({b[0] + i * step, b[1] + j * step, b[2] + k * step});
        }
        std::sort(need.begin(), need.end());
        need.erase(std::unique(need.begin(), need.end()), need.end());
        std::vector<Point> todo;
        std::set_difference(need.begin(), need.end(), known.points.begin(), known.points.end(),
                            std::back_inserter(todo));
        std::vector<Point>().swap(need);
        const std::uint64_t centreRays = shift == 0 ? set.size() * std::uint64_t(kBrick * kBrick * kBrick) : 0;
        const std::uint64_t levelBytes = todo.size() * (sizeof(Point) + sizeof(float)) +
                                         set.size() * std::uint64_t(cells) * sizeof(float);
        if (known.bytes() + levelBytes + mValues.size() * sizeof(float) > settings.budgetBytes) return false;
        planned += todo.size() + centreRays;
        for (const std::uint32_t a : set)  // at most: bricks that fail their lattice tests skip them
            if (!steepTraced[a] && shift > 0) planned += mSteepStart[a + 1] - mSteepStart[a];

        std::vector<float> values(todo.size());
        forEachParallel(todo.size(), makeEvaluator, progress, done, planned, [&](std::size_t i, Evaluator& eval) {
            const Point& p = todo[i];
            values[i] = float(eval(Vec3(p[0], p[1], p[2]), l));
            return std::uint64_t(1);
        });
        {
            Known merged;
            merged.points.resize(known.points.size() + todo.size());
            merged.values.resize(merged.points.size());
            std::size_t a = 0, b = 0;
            for (std::size_t o = 0; o < merged.points.size(); ++o) {
                const bool fromKnown = b == todo.size() || (a < known.points.size() && known.points[a] < todo[b]);
                merged.points[o] = fromKnown ? known.points[a] : todo[b];
                merged.values[o] = fromKnown ? known.values[a++] : values[b++];
            }
            known = std::move(merged);
        }

        // Each brick's grid at S, and whether it passes its tests.
        std::vector<float> grids(set.size() * std::size_t(cells));
        std::vector<std::uint8_t> pass(set.size()), nearPass(set.size());
        forEachParallel(set.size(), makeEvaluator, progress, done, planned, [&](std::size_t a, Evaluator& eval) {
            std::uint64_t rays = 0;
            const Brick& b = mBricks[set[a]];
            float* g = &grids[a * std::size_t(cells)];
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j)
                    for (int k = 0; k < n; ++k)
                        g[(i * n + j) * n + k] = known.at({b[0] + i * S, b[1] + j * S, b[2] + k * S});
            bool ok = true;
            if (shift > 0) {
                for (int i = 0; i < m && ok; ++i)
                    for (int j = 0; j < m && ok; ++j)
                        for (int k = 0; k < m && ok; ++k) {
                            if ((i | j | k) % 2 == 0) continue;  // a point of the level itself
                            const double exact = known.at({b[0] + i * step, b[1] + j * step, b[2] + k * step});
                            ok = accepted(interpolate(g, n, 0.5 * i, 0.5 * j, 0.5 * k), exact);
                        }
            } else {
                // Every cell centre against an exact ray, as the lattice alone and with the
                // near field; the near field is also tested at the brick's own lattice points
                // (their exact τ is known), since it does not reproduce them by construction.
                // The steep cells' centres are among these points.
                const NearField nearField = makeNearField ? makeNearField() : NearField{};
                auto withNear = [&](const Vec3& x) {
                    Vec3 e;
                    const double local = nearField(x, l, e);
                    return local + interpolate(g, n, e.x - b[0], e.y - b[1], e.z - b[2]);
                };
                bool plain = true, near = bool(nearField);
                for (int i = 0; i < kBrick && (plain || near); ++i)
                    for (int j = 0; j < kBrick && (plain || near); ++j)
                        for (int k = 0; k < kBrick && (plain || near); ++k) {
                            const Vec3 c(b[0] + i + 0.5, b[1] + j + 0.5, b[2] + k + 0.5);
                            const double exact = eval(c, l);
                            ++rays;
                            plain = plain && accepted(interpolate(g, n, i + 0.5, j + 0.5, k + 0.5), exact);
                            near = near && accepted(withNear(c), exact);
                        }
                near = near && !plain;
                for (int i = 0; i < kBrick && near; ++i)
                    for (int j = 0; j < kBrick && near; ++j)
                        for (int k = 0; k < kBrick && near; ++k)
                            near = accepted(withNear(Vec3(b[0] + i, b[1] + j, b[2] + k)), g[(i * n + j) * n + k]);
                nearPass[a] = near ? 1 : 0;
                pass[a] = plain || near ? 1 : 0;
                return rays;
            }
            const std::size_t first = mSteepStart[set[a]], last = mSteepStart[set[a] + 1];
            if (ok && first < last && !steepTraced[set[a]]) {
                for (std::size_t c = first; c < last; ++c) {
                    const Brick& cell = mSteep[c];
                    steepTau[c] = float(eval(Vec3(cell[0] + 0.5, cell[1] + 0.5, cell[2] + 0.5), l));
                }
                rays += last - first;
                steepTraced[set[a]] = 1;
            }
            const double inv = 1.0 / S;
            for (std::size_t c = first; c < last && ok; ++c) {
                const Brick& cell = mSteep[c];
                ok = accepted(interpolate(g, n, (cell[0] - b[0] + 0.5) * inv, (cell[1] - b[1] + 0.5) * inv,
                                          (cell[2] - b[2] + 0.5) * inv),
                              steepTau[c]);
            }
            pass[a] = ok ? 1 : 0;
            return rays;
        });

        failing.clear();
        for (std::size_t a = 0; a < set.size(); ++a) {
            if (!pass[a]) {
                failing.push_back(set[a]);
                continue;
            }
            Record& r = mRecords[std::size_t(set[a]) * mLights + l];
            r.shift = shift;
            r.near = nearPass[a] != 0;
            mStats.nearField += nearPass[a];
            r.offset = mValues.size();
            mValues.insert(mValues.end(), grids.begin() + std::ptrdiff_t(a * cells),
                           grids.begin() + std::ptrdiff_t((a + 1) * cells));
            ++mStats.perLevel[3 - shift];
        }
        return true;
    };

    // Under `auto`, a level is worth its rays where the bricks it lets pass save more exact
    // shadow rays than it traces. Pass rates differ by medium and level (a smoke's bricks
    // rarely pass at S = 2 or 1, a cloud's often pass at 1 after failing at 4), so a pilot
    // of evenly spread bricks measures both before the rest commit; a skipped level's
    // points are traced by the next level if it goes ahead.
    const bool gated = std::isfinite(settings.exactRaysPerBrick);
    for (int shift = 3; shift >= 0 && !active.empty(); --shift) {
        std::vector<std::uint32_t> failing, rest, pilot;
        if (!gated || active.size() <= 2 * kPilotBricks) {
            if (gated && 2 * levelCost(shift) > settings.exactRaysPerBrick) break;  // finer costs more
            if (!level(shift, active, failing)) break;
            active = std::move(failing);
            continue;
        }
        const std::size_t stride = active.size() / kPilotBricks;
        for (std::size_t a = 0; a < active.size(); ++a) (a % stride == 0 ? pilot : rest).push_back(active[a]);
        const std::uint64_t before = done.load();
        const std::size_t passedBefore = mStats.perLevel[3 - shift];
        if (!level(shift, pilot, failing)) break;
        const double cost = double(done.load() - before) / double(pilot.size());
        const double passRate = double(mStats.perLevel[3 - shift] - passedBefore) / double(pilot.size());
        std::vector<std::uint32_t> restFailing;
        if (passRate * settings.exactRaysPerBrick >= cost) {
            if (!level(shift, rest, restFailing)) {
                restFailing = rest;  // over budget: the rest go on failing
                shift = -1;          // and no finer level is tried
            }
        } else {
            restFailing = std::move(rest);
        }
        active.clear();
        std::merge(failing.begin(), failing.end(), restFailing.begin(), restFailing.end(), std::back_inserter(active));
    }
    mStats.perLevel[4] += active.size();  // exact shadow rays there
    doneTotal = done;
}

}  // namespace vdbmarch
