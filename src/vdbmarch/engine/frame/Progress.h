#pragma once
/// @file Progress.h
/// Progress of a frame's phases, for a display: what is reported and how it is counted.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>

namespace vdbmarch {

/// @brief How far one phase of a frame is: a report for a progress display.
struct RenderProgress {
    enum class Phase { LightCache, Tiles };
    Phase phase = Phase::Tiles;
    std::uint64_t done = 0;   ///< lattice points (light cache) or image tiles finished
    std::uint64_t total = 0;  ///< > 0
    double elapsedSeconds = 0;  ///< since the phase started
    double etaSeconds = -1;     ///< estimated time left, elapsed · (1 − f) / f for f = fraction(); < 0 when f = 0
    /// The share of the phase's expected work done, where the phase weighs its items
    /// (the tiles by the steps their rays will take); < 0: items count alike.
    double workFraction = -1;

    double fraction() const {
        if (workFraction >= 0) return done >= total ? 1.0 : std::min(workFraction, 1.0);
        return total > 0 ? double(done) / double(total) : 1.0;
    }
};

/// Counts the finished work of one phase and calls the progress callback when the interval
/// has elapsed, from the worker that just finished something: the one whose compare-exchange
/// moves the next report time forward reports, and a report still running makes the others
/// skip theirs, so the callback never runs twice at once. No polling thread; it only counts,
/// so pixels cannot depend on it.
class ProgressMeter {
public:
    using Callback = std::function<void(const RenderProgress&)>;

    /// @brief `callback` (none if empty) at most once per `interval` seconds.
    ProgressMeter(const Callback& callback, double interval, RenderProgress::Phase phase, std::uint64_t total)
        : mCallback(callback ? &callback : nullptr), mPhase(phase), mTotal(total),
          mInterval(intervalNs(interval)), mStart(std::chrono::steady_clock::now()),
          mNext(mInterval) {}

    bool active() const { return mCallback != nullptr; }

    /// @brief Weighs the items: their expected work adds up to `total` (0: unweighted).
    void setWorkTotal(std::uint64_t total) { mWorkTotal = total; }

    /// @brief `n` more items done (of expected work `work`, when weighted); reports if the
    /// interval has elapsed.
    void add(std::uint64_t n, std::uint64_t work = 0) {
        if (!mCallback) return;
        mWork.fetch_add(work, std::memory_order_relaxed);
        mDone.fetch_add(n, std::memory_order_relaxed);
        const std::int64_t now = elapsedNs();
        std::int64_t next = mNext.load(std::memory_order_relaxed);
        if (now < next || !mNext.compare_exchange_strong(next, now + mInterval, std::memory_order_relaxed)) return;
        if (mBusy.exchange(true, std::memory_order_acquire)) return;
        // Read under the busy flag, so successive reports never go backwards.
        const std::uint64_t done = mDone.load(std::memory_order_relaxed);
        if (done < mTotal.load(std::memory_order_relaxed)) {  // the last item's report is finish()'s
            report(done);
            mReported.store(true, std::memory_order_relaxed);
        }
        mBusy.store(false, std::memory_order_release);
    }

    /// @brief Raises the total to `total` if larger: a phase that plans its work as it goes.
    void raiseTotal(std::uint64_t total) {
        std::uint64_t t = mTotal.load(std::memory_order_relaxed);
        while (t < total && !mTotal.compare_exchange_weak(t, total, std::memory_order_relaxed)) {
        }
    }

    /// @brief `n` more items done, without a report (a task's remainder as it ends).
    void count(std::uint64_t n) { mDone.fetch_add(n, std::memory_order_relaxed); }

    /// @brief After the phase, from the calling thread: the closing report at done = total,
    /// if the phase made any report (a short phase reports nothing at all). A phase that
    /// planned more than it did gives its real total.
    void finish(std::uint64_t total = 0) {
        if (total > 0) mTotal.store(total, std::memory_order_relaxed);
        if (mCallback && mReported.load(std::memory_order_relaxed)) report(mTotal.load(std::memory_order_relaxed));
    }

private:
    static std::int64_t intervalNs(double seconds) {
        if (!(seconds > 0)) return 0;
        return std::int64_t(std::min(seconds, 1e9) * 1e9);
    }
    std::int64_t elapsedNs() const {
        return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - mStart).count();
    }
    void report(std::uint64_t done) const {
        RenderProgress p;
        p.phase = mPhase;
        p.done = done;
        p.total = std::max(mTotal.load(std::memory_order_relaxed), done);
        p.elapsedSeconds = double(elapsedNs()) * 1e-9;
        if (mWorkTotal > 0)
            p.workFraction = std::min(1.0, double(mWork.load(std::memory_order_relaxed)) / double(mWorkTotal));
        const double f = p.fraction();
        p.etaSeconds = f > 0 ? p.elapsedSeconds * (1 - f) / f : -1.0;
        (*mCallback)(p);
    }

    const Callback* mCallback;
    RenderProgress::Phase mPhase;
    std::atomic<std::uint64_t> mTotal;
    std::int64_t mInterval;
    std::chrono::steady_clock::time_point mStart;
    std::atomic<std::int64_t> mNext;
    std::atomic<std::uint64_t> mDone{0};
    std::uint64_t mWorkTotal = 0;
    std::atomic<std::uint64_t> mWork{0};
    std::atomic<bool> mBusy{false}, mReported{false};
};

}  // namespace vdbmarch
