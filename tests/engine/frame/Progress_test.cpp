/// @file Progress_test.cpp
/// Progress of a frame (RenderOptions::progress) and its text (app/Progress.h): reports
/// come from the workers at most one at a time, never go backwards, end with done = total,
/// and never change a pixel; the text has percent, elapsed and ETA, one line per report or
/// one line rewritten with '\r' on a terminal; $VDBMARCH_PROGRESS_INTERVAL is validated.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <regex>
#include <string>
#include <vector>

#include "support/TestVolumes.h"
#include "vdbmarch/pipeline/log/Progress.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {
namespace {

using Phase = RenderProgress::Phase;

const LoadedVolume& box() {
    static const LoadedVolume v =
        test::loadThroughFile(test::makeBox(openvdb::Coord(0), openvdb::Coord(23), 1.0f), "progress-box.vdb");
    return v;
}

RenderSettings boxScene(bool lightCache) {
    RenderSettings s;
    s.camera.width = 320;
    s.camera.height = 180;
    s.render.light_cache = lightCache ? LightCacheMode::On : LightCacheMode::Off;
    return s;
}

/// Every report of one render, and whether two ever overlapped.
struct Recorder {
    std::mutex mutex;
    std::vector<RenderProgress> reports;
    std::atomic<int> inside{0};
    std::atomic<bool> overlapped{false};

    RenderOptions options(int threads) {
        RenderOptions o;
        o.threads = threads;
        o.progressInterval = 1e-4;  // as often as the workers finish something
        o.progress = [this](const RenderProgress& p) {
            if (inside.fetch_add(1) != 0) overlapped = true;
            {
                std::lock_guard<std::mutex> lock(mutex);
                reports.push_back(p);
            }
            inside.fetch_sub(1);
        };
        return o;
    }
    std::vector<RenderProgress> of(Phase phase) const {
        std::vector<RenderProgress> r;
        for (const auto& p : reports)
            if (p.phase == phase) r.push_back(p);
        return r;
    }
};

void expectWellFormed(const std::vector<RenderProgress>& r, std::uint64_t total, const char* what) {
    ASSERT_GE(r.size(), 2u) << what << ": no report before the last";
    for (std::size_t i = 0; i < r.size(); ++i) {
        EXPECT_EQ(r[i].total, total) << what << " report " << i;
        EXPECT_GE(r[i].done, 1u) << what << " report " << i;
        EXPECT_LE(r[i].done, total) << what << " report " << i;
        EXPECT_GE(r[i].etaSeconds, 0.0) << what << " report " << i;
        if (i > 0) {
            EXPECT_GE(r[i].done, r[i - 1].done) << what << ": report " << i << " went backwards";
            EXPECT_GE(r[i].elapsedSeconds, r[i - 1].elapsedSeconds) << what << " report " << i;
        }
        if (i + 1 < r.size()) {
            EXPECT_LT(r[i].done, total) << what << ": 100% before the last report";
        }
    }
    EXPECT_EQ(r.back().done, total) << what;
    EXPECT_EQ(r.back().etaSeconds, 0.0) << what;
}

TEST(Progress, TilesAndLightCacheReportOneAtATimeAndEndAtTotal) {
    for (int threads : {1, 2}) {
        RenderSettings s = boxScene(true);
        Recorder rec;
        const RenderOutput out = renderImage(s, *box().medium, rec.options(threads));
        EXPECT_FALSE(rec.overlapped) << threads << " threads: two reports ran at once";
        // Tiles of 16x16: 20 x 12 (the last row of tiles is 4 pixels high).
        expectWellFormed(rec.of(Phase::Tiles), 20 * 12, "tiles");
        // The cache plans its shadow rays level by level: its total only grows, until the
        // last report gives the rays it traced (a brick that fails a test early traces
        // fewer than planned).
        const auto cache = rec.of(Phase::LightCache);
        ASSERT_GE(cache.size(), 2u);
        for (std::size_t i = 0; i < cache.size(); ++i) {
            EXPECT_LE(cache[i].done, cache[i].total) << i;
            if (i > 0) {
                EXPECT_GE(cache[i].done, cache[i - 1].done) << i;
            }
            if (i > 0 && i + 1 < cache.size()) {
                EXPECT_GE(cache[i].total, cache[i - 1].total) << i;
            }
        }
        EXPECT_EQ(cache.back().done, out.stats.lightCache.shadowRays);
        EXPECT_EQ(cache.back().total, out.stats.lightCache.shadowRays);
        // The cache is built before the first tile.
        ASSERT_FALSE(rec.reports.empty());
        EXPECT_EQ(rec.reports.front().phase, Phase::LightCache);
        EXPECT_EQ(rec.reports.back().phase, Phase::Tiles);
        EXPECT_GT(out.stats.lightCache.bytes, 0u);
    }
}

TEST(Progress, ReportsNeverChangeAPixel) {
    for (bool lightCache : {false, true}) {
        RenderSettings quietScene = boxScene(lightCache), reportedScene = boxScene(lightCache);
        const RenderOutput quiet = renderImage(quietScene, *box().medium, RenderOptions{});
        Recorder rec;
        const RenderOutput reported = renderImage(reportedScene, *box().medium, rec.options(2));
        ASSERT_FALSE(rec.reports.empty());
        ASSERT_EQ(quiet.image.values.size(), reported.image.values.size());
        EXPECT_EQ(quiet.image.values, reported.image.values) << "light cache " << lightCache;
        EXPECT_EQ(quiet.stats.samples, reported.stats.samples);
        EXPECT_EQ(quiet.stats.shadowSamples, reported.stats.shadowSamples);
    }
}

// Issue 15 item 8: a cloud at the bottom of the frame, its first (top) tiles empty sky.
// Counting tiles alike promised the whole frame's time at a fraction of it; weighted by
// the steps their rays take, the reported fraction follows the work really done — the
// camera and shadow samples of the tiles finished, counted by rendering each row of tiles
// alone — within 30 % from 20 % on, so the ETA (elapsed · (1 − f) / f) is as close.
// Counts, not seconds: no timing enters the check.
TEST(Progress, TheReportedFractionFollowsTheWorkOfAFrameStartingInEmptySky) {
    RenderSettings s;
    s.camera.width = 320;
    s.camera.height = 320;
    // The box's M, [−1, 24]³, fills about the lowest third of the frame.
    s.camera.eye = Vec3(11.5, 30, 80);
    s.camera.lookat = Vec3(11.5, 30, 0);
    s.render.light_cache = LightCacheMode::Off;
    Recorder rec;
    RenderOptions o = rec.options(1);  // one thread: tiles finish in order
    renderImage(s, *box().medium, o);
    // The work of each row of 16² tiles: its samples plus one per camera ray.
    const int tilesX = 20, rows = 20;
    std::vector<double> rowWork;
    double total = 0;
    for (int r = 0; r < rows; ++r) {
        RenderSettings band = s;
        RenderOptions q;
        q.threads = 1;
        q.window.kind = WindowRequest::Kind::Crop;
        q.window.crop = PixelWindow{0, 16 * r, 320, 16 * r + 16};
        const RenderOutput out = renderImage(band, *box().medium, q);
        rowWork.push_back(double(out.stats.samples + out.stats.shadowSamples + out.stats.cameraRays));
        total += rowWork.back();
    }
    int checked = 0;
    double worst = 0, tilesAtFifth = -1;
    for (const RenderProgress& p : rec.reports) {
        if (p.phase != Phase::Tiles || p.fraction() < 0.2 || p.done >= p.total) continue;
        double done = 0;  // the work of the first p.done tiles, a partial row pro rata
        for (int r = 0; r < rows; ++r) {
            const double tiles = std::clamp(double(p.done) - r * tilesX, 0.0, double(tilesX));
            done += rowWork[std::size_t(r)] * tiles / tilesX;
        }
        worst = std::max(worst, std::abs((done / total) / p.fraction() - 1));
        if (tilesAtFifth < 0) tilesAtFifth = double(p.done) / double(p.total);
        ++checked;
    }
    EXPECT_GT(checked, 3);
    EXPECT_LT(worst, 0.3);
    RecordProperty("worst_fraction_error", std::to_string(worst));
    // Counting tiles alike would have said far more than the 20 % of the work done there.
    EXPECT_GT(tilesAtFifth, 0.4);
}

TEST(Progress, AShortPhaseReportsNothing) {
    RenderSettings s = boxScene(false);
    s.camera.width = 16;
    s.camera.height = 16;
    Recorder rec;
    RenderOptions o = rec.options(2);
    o.progressInterval = 3600;
    renderImage(s, *box().medium, o);
    EXPECT_TRUE(rec.reports.empty()) << rec.reports.size() << " reports";
}

RenderProgress progress(Phase phase, std::uint64_t done, std::uint64_t total, double elapsed, double eta) {
    RenderProgress p;
    p.phase = phase;
    p.done = done;
    p.total = total;
    p.elapsedSeconds = elapsed;
    p.etaSeconds = eta;
    return p;
}

TEST(Progress, TextHasPercentElapsedAndEta) {
    EXPECT_EQ(describeProgress(progress(Phase::Tiles, 1234, 2940, 12.34, 17.04)),
              "render 41% (1234/2940 tiles), 12.3 s elapsed, ETA 17.0 s");
    EXPECT_EQ(describeProgress(progress(Phase::LightCache, 2, 5, 1, 1.5)),
              "light cache 40% (2/5 shadow rays), 1.0 s elapsed, ETA 1.5 s");
    // Rounded down: 100% only when everything is done.
    EXPECT_EQ(describeProgress(progress(Phase::Tiles, 9999, 10000, 100, 0.01)),
              "render 99% (9999/10000 tiles), 1 min 40 s elapsed, ETA 0.0 s");
    EXPECT_EQ(describeProgress(progress(Phase::Tiles, 7, 7, 3, 0)), "render 100% (7/7 tiles), 3.0 s elapsed, ETA 0.0 s");
    EXPECT_EQ(describeProgress(progress(Phase::Tiles, 0, 7, 3, -1)), "render 0% (0/7 tiles), 3.0 s elapsed, ETA unknown");
    EXPECT_EQ(describeDuration(59.9), "59.9 s");
    EXPECT_EQ(describeDuration(59.96), "1 min 00 s");
    EXPECT_EQ(describeDuration(3599.4), "59 min 59 s");
    EXPECT_EQ(describeDuration(7380), "2 h 03 min");
}

TEST(Progress, OffATerminalEachReportIsALine) {
    ProgressText text(false);
    EXPECT_EQ(text.update(progress(Phase::Tiles, 1, 4, 1, 3)),
              "vdbmarch: render 25% (1/4 tiles), 1.0 s elapsed, ETA 3.0 s\n");
    EXPECT_EQ(text.update(progress(Phase::Tiles, 4, 4, 4, 0)),
              "vdbmarch: render 100% (4/4 tiles), 4.0 s elapsed, ETA 0.0 s\n");
    EXPECT_EQ(text.close(), "");
}

TEST(Progress, OnATerminalOneLineIsRewrittenAndEnded) {
    ProgressText text(true);
    const std::string a = text.update(progress(Phase::Tiles, 1, 40, 1, 3000));
    EXPECT_EQ(a, "\rvdbmarch: render 2% (1/40 tiles), 1.0 s elapsed, ETA 50 min 00 s");
    // A shorter text is padded over the longer one before it.
    const std::string b = text.update(progress(Phase::Tiles, 20, 40, 2, 2));
    EXPECT_EQ(b, "\rvdbmarch: render 50% (20/40 tiles), 2.0 s elapsed, ETA 2.0 s" + std::string(4, ' '));
    EXPECT_EQ(b.size(), a.size());
    // The last report ends the line; nothing is left open.
    const std::string c = text.update(progress(Phase::Tiles, 40, 40, 4, 0));
    EXPECT_EQ(c, "\rvdbmarch: render 100% (40/40 tiles), 4.0 s elapsed, ETA 0.0 s\n");
    EXPECT_EQ(text.close(), "");
    // An interrupted phase leaves the line open: close() ends it once.
    text.update(progress(Phase::LightCache, 1, 9, 1, 8));
    EXPECT_EQ(text.close(), "\n");
    EXPECT_EQ(text.close(), "");
}

/// Sets $VDBMARCH_PROGRESS_INTERVAL for one scope (each test runs in its own process).
struct IntervalEnv {
    explicit IntervalEnv(const char* value) {
        if (value)
            ::setenv(kProgressIntervalEnv, value, 1);
        else
            ::unsetenv(kProgressIntervalEnv);
    }
    ~IntervalEnv() { ::unsetenv(kProgressIntervalEnv); }
};

TEST(Progress, IntervalFromTheEnvironment) {
    {
        IntervalEnv env(nullptr);
        EXPECT_EQ(progressIntervalSeconds(), 10.0);
    }
    {
        IntervalEnv env("");
        EXPECT_EQ(progressIntervalSeconds(), 10.0);
    }
    for (const auto& [text, value] : std::vector<std::pair<const char*, double>>{
             {"0.05", 0.05}, {"30", 30.0}, {"1e-3", 0.001}, {"86400", 86400.0}}) {
        IntervalEnv env(text);
        EXPECT_EQ(progressIntervalSeconds(), value) << text;
    }
    for (const char* bad : {"abc", "0", "-1", "0.0009", "86401", "inf", "nan", "1s", " 1", "1 ", "1e999"}) {
        IntervalEnv env(bad);
        try {
            progressIntervalSeconds();
            ADD_FAILURE() << "'" << bad << "' was accepted";
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Usage) << bad;
            EXPECT_NE(std::string(e.what()).find("VDBMARCH_PROGRESS_INTERVAL='"), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace vdbmarch
