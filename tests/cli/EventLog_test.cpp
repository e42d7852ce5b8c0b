// The logs a farm reads: one JSON object per line with the documented fields, Alfred's
// ALF_PROGRESS lines, and --log-file.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

#include "cli/PipelineTestSupport.h"

namespace vdbmarch {
namespace {

using nlohmann::json;
using test::contains;
using test::q;

/// Every line of `text` parsed as JSON (a line that does not parse fails the test).
std::vector<json> jsonLines(const std::string& text) {
    std::vector<json> events;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        try {
            events.push_back(json::parse(line));
        } catch (const json::exception& e) {
            ADD_FAILURE() << "not JSON: [" << line << "]: " << e.what();
        }
    }
    return events;
}

/// The schema of docs/pipeline.md: fields every event of a kind has, and their types.
void checkSchema(const json& e) {
    ASSERT_TRUE(e.is_object());
    ASSERT_TRUE(e["time"].is_string());
    EXPECT_EQ(e["time"].get<std::string>().size(), 24u) << e;  // 2026-12-18T03:04:05.678Z
    const std::string ev = e["event"];
    const auto has = [&](const char* k, json::value_t t) {
        ASSERT_TRUE(e.contains(k)) << ev << " lacks " << k << ": " << e;
        EXPECT_TRUE(e[k].type() == t || (t == json::value_t::number_float && e[k].is_number()))
            << ev << "." << k << ": " << e;
    };
    using V = json::value_t;
    if (ev == "start") {
        has("version", V::string);
        has("command", V::string);
    } else if (ev == "frame_start") {
        has("frame", V::number_unsigned);
        has("index", V::number_unsigned);
        has("count", V::number_unsigned);
        has("input", V::string);
        has("output", V::string);
    } else if (ev == "frame_end") {
        has("frame", V::number_unsigned);
        has("status", V::string);
        if (e["status"] == "rendered") {
            has("seconds", V::number_float);
            has("render_seconds", V::number_float);
            has("camera_rays", V::number_unsigned);
            has("samples", V::number_unsigned);
            has("shadow_samples", V::number_unsigned);
        }
        if (e["status"] == "failed") {
            has("exit_code", V::number_unsigned);
            has("error", V::string);
        }
    } else if (ev == "progress") {
        has("phase", V::string);
        has("done", V::number_unsigned);
        has("total", V::number_unsigned);
        has("elapsed_seconds", V::number_float);
    } else if (ev == "warning" || ev == "info") {
        has("message", V::string);
    } else if (ev == "error") {
        has("message", V::string);
        has("exit_code", V::number_unsigned);
    } else if (ev == "summary") {
        has("exit_code", V::number_unsigned);
        has("seconds", V::number_float);
    } else {
        ADD_FAILURE() << "undocumented event " << e;
    }
}

int lineCountOf(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

std::vector<std::string> names(const std::vector<json>& events) {
    std::vector<std::string> n;
    for (const auto& e : events) n.push_back(e["event"]);
    return n;
}

TEST(EventLog, ASequenceLogsEveryEventAsOneJsonLine) {
    test::CliScratch dir;
    for (int f : {1, 2, 4}) test::writeMovingBlob(dir.file("b." + std::to_string(f) + ".vdb"), f);
    std::string out, err;
    const int code = test::runCli("render " + q(dir.file("b.$F.vdb")) + " -o " + q(dir.file("o.$F.exr")) +
                                      " --frames 1-4 --res 160x90 --spp 2 --log-format json --threads 1",
                                  &out, &err);
    EXPECT_EQ(code, 3);
    const std::vector<json> events = jsonLines(err);
    for (const auto& e : events) checkSchema(e);
    const auto n = names(events);
    ASSERT_GE(n.size(), 10u) << err;
    EXPECT_EQ(n.front(), "start");
    EXPECT_EQ(n.back(), "summary");
    EXPECT_EQ(std::count(n.begin(), n.end(), "frame_start"), 4);
    EXPECT_EQ(std::count(n.begin(), n.end(), "frame_end"), 4);
    EXPECT_EQ(events.back()["failed"], json::array({3}));
    EXPECT_EQ(events.back()["rendered"], json::array({1, 2, 4}));
    EXPECT_EQ(events.back()["exit_code"], 3);
    for (const auto& e : events)
        if (e["event"] == "frame_end" && e["frame"] == 3) {
            EXPECT_EQ(e["status"], "failed");
            EXPECT_EQ(e["exit_code"], 3);
        }
    EXPECT_TRUE(out.empty()) << out;
}

/// A frame slow enough for several progress reports at a 10 ms interval.
struct SlowFrame {
    test::CliScratch dir;
    std::string args;
    SlowFrame() {
        test::writeMovingBlob(dir.file("b.vdb"), 1);
        args = "render " + q(dir.file("b.vdb")) + " -o " + q(dir.file("o.exr")) + " --res 320x180 --spp 4 --threads 1";
    }
};

constexpr const char* kFast = "VDBMARCH_PROGRESS_INTERVAL=0.01";

TEST(EventLog, ProgressEventsAreInTheJsonLog) {
    SlowFrame f;
    const test::CliRun r = test::runGuarded(f.args + " --log-format json", 120, 8388608, kFast);
    ASSERT_EQ(r.code, 0) << r.err;
    const std::vector<json> events = jsonLines(r.err);
    for (const auto& e : events) checkSchema(e);
    int progress = 0;
    std::uint64_t lastDone = 0;
    for (const auto& e : events)
        if (e["event"] == "progress" && e["phase"] == "render") {
            ++progress;
            EXPECT_GE(e["done"].get<std::uint64_t>(), lastDone);
            lastDone = e["done"];
            EXPECT_EQ(e["total"], 240);  // 20 x 12 tiles of 16 pixels
        }
    EXPECT_GE(progress, 2) << r.err;
    EXPECT_EQ(lastDone, 240u);
    EXPECT_EQ(names(events).back(), "summary");
}

TEST(EventLog, AlfredProgressLinesRiseTo100OnStdout) {
    // With a light cache the build's own 0-100 % must not reach 100 before the image does.
    for (const char* extra : {" --light-cache off", " --light-cache on"}) {
        SlowFrame f;
        const test::CliRun r = test::runGuarded(f.args + extra + " --progress alfred", 120, 8388608, kFast);
        ASSERT_EQ(r.code, 0) << r.err;
        EXPECT_TRUE(r.err.empty()) << r.err;
        std::istringstream in(r.out);
        int last = -1, lines = 0;
        for (std::string line; std::getline(in, line); ++lines) {
            int percent = -1;
            char tail = 0;
            ASSERT_EQ(std::sscanf(line.c_str(), "ALF_PROGRESS %d%c", &percent, &tail), 2) << line;
            EXPECT_EQ(tail, '%') << line;
            EXPECT_GT(percent, last) << "ALF_PROGRESS must rise: " << r.out;
            if (percent == 100) {
                EXPECT_EQ(lines + 1, lineCountOf(r.out)) << "100% only at the end: " << r.out;
            }
            last = percent;
        }
        EXPECT_GE(lines, 3) << extra << r.out;
        EXPECT_EQ(last, 100) << extra;
    }
}

TEST(EventLog, AlfredProgressCoversTheWholeSequence) {
    test::CliScratch dir;
    for (int fr = 1; fr <= 4; ++fr) test::writeMovingBlob(dir.file("b." + std::to_string(fr) + ".vdb"), fr);
    std::string out;
    ASSERT_EQ(test::runCli("render " + q(dir.file("b.$F.vdb")) + " -o " + q(dir.file("o.$F.exr")) +
                               " --res 48x27 --progress alfred --log-format json",
                           &out),
              0);
    EXPECT_TRUE(contains(out, "ALF_PROGRESS 25%\nALF_PROGRESS 50%\nALF_PROGRESS 75%\nALF_PROGRESS 100%\n")) << out;
}

TEST(EventLog, LogFileAppendsAndStderrKeepsOnlyTheError) {
    test::CliScratch dir;
    test::writeMovingBlob(dir.file("b.vdb"), 1);
    const std::string log = dir.file("job.log");
    std::string err;
    ASSERT_EQ(test::runCli("render " + q(dir.file("b.vdb")) + " -o " + q(dir.file("o.exr")) +
                               " --res 48x27 --log-format json --log-file " + q(log),
                           nullptr, &err),
              0);
    EXPECT_TRUE(err.empty()) << err;
    EXPECT_EQ(test::runCli("render " + q(dir.file("missing.vdb")) + " -o " + q(dir.file("o.exr")) +
                               " --log-format json --log-file " + q(log),
                           nullptr, &err),
              3);
    EXPECT_TRUE(test::isOneErrorLine(err)) << err;
    const std::vector<json> events = jsonLines(test::readFile(log));
    const auto n = names(events);
    EXPECT_EQ(std::count(n.begin(), n.end(), "start"), 2) << "appended, not replaced";
    EXPECT_EQ(n.back(), "summary");
    EXPECT_EQ(events.back()["exit_code"], 3);
    EXPECT_EQ(events[events.size() - 2]["event"], "error");
    EXPECT_EQ(test::runCli("render " + q(dir.file("b.vdb")) + " -o " + q(dir.file("o.exr")) + " --log-file " +
                               q(dir.file("no/such/dir/job.log")),
                           nullptr, &err),
              4);
    EXPECT_TRUE(test::isOneErrorLine(err)) << err;
}

TEST(EventLog, UsageErrorsAreJsonTooWhenAsked) {
    std::string err;
    EXPECT_EQ(test::runCli("render --no-such-flag --log-format json", nullptr, &err), 2);
    const std::vector<json> events = jsonLines(err);
    ASSERT_EQ(events.size(), 2u) << err;
    EXPECT_EQ(events[0]["event"], "error");
    EXPECT_EQ(events[1]["event"], "summary");
    EXPECT_EQ(test::runCli("render x.vdb -o o.exr --log-format json --progress bogus", nullptr, &err), 2);
    const std::vector<json> lines = jsonLines(err);
    ASSERT_EQ(lines.size(), 2u) << err;
    EXPECT_EQ(lines[0]["event"], "error");
    // A JSON log that cannot be opened is the one error told in plain text: the stream
    // meant for the JSON is what failed, and a person must see why.
    EXPECT_EQ(test::runCli("render x.vdb -o o.exr --log-format json --log-file /no/such/dir/log.jsonl", nullptr, &err),
              4);
    EXPECT_TRUE(test::isOneErrorLine(err)) << err;
    EXPECT_TRUE(contains(err, "/no/such/dir/log.jsonl")) << err;
    EXPECT_EQ(test::runCli("render --log-format yaml", nullptr, &err), 2);
    EXPECT_TRUE(test::isOneErrorLine(err)) << err;
    EXPECT_TRUE(contains(err, "text or json")) << err;
}

}  // namespace
}  // namespace vdbmarch
