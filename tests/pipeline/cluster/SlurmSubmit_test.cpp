// `vdbmarch submit` on a real one-node Slurm cluster started by the test: an 8-frame
// sequence in chunks and a 4-tile frame with its dependent merge, every output equal to
// the local render bit for bit. Plus the submit plan's own checks, which need no cluster.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <sstream>

#include "cli/PipelineTestSupport.h"
#include "pipeline/cluster/SlurmTestCluster.h"

namespace vdbmarch {
namespace {

using test::contains;
using test::q;

/// Runs `vdbmarch submit ARGS` against `cluster`, waits for its jobs, returns their ids.
std::vector<std::string> submitAndWait(const test::SlurmTestCluster& cluster, const std::string& args) {
    std::string out, err;
    EXPECT_EQ(test::runCli("submit " + args, &out, &err), 0) << err;
    std::vector<std::string> ids;
    std::istringstream in(out);
    for (std::string role, id; in >> role >> id;) ids.push_back(id);
    std::string why;
    EXPECT_FALSE(ids.empty()) << out << err;
    EXPECT_TRUE(cluster.waitFor(ids, 300, why)) << why;
    return ids;
}

std::string frameName(const test::CliScratch& d, const char* stem, int f) {
    char b[64];
    std::snprintf(b, sizeof b, "%s.%04d.exr", stem, f);
    return d.file(b);
}

void eightFrameSequence(const test::SlurmTestCluster& cluster) {
    test::CliScratch dir;
    for (int f = 1; f <= 8; ++f) test::writeMovingBlob(dir.file("b." + std::to_string(f) + ".vdb"), f);
    const std::string render = "render " + q(dir.file("b.$F.vdb")) + " --res 64x36 --spp 2";
    ASSERT_EQ(test::runCli(render + " -o " + q(dir.file("local.####.exr")) + " --frames 1-8"), 0);
    const auto start = std::chrono::steady_clock::now();
    const auto ids = submitAndWait(cluster, "--frames 1-8 --chunk 2 --job-dir " + q(dir.file("job")) + " -- " + render +
                                   " -o " + q(dir.file("farm.####.exr")));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(ids.size(), 1u);
    for (int f = 1; f <= 8; ++f) {
        const test::RawExr farm = test::readRawExr(frameName(dir, "farm", f));
        ASSERT_TRUE(farm.ok) << "frame " << f << " missing; " << cluster.logs();
        EXPECT_EQ(farm.pixels, test::readRawExr(frameName(dir, "local", f)).pixels) << "frame " << f;
    }
    // Each of the 4 tasks logged JSON and Alfred progress.
    for (int t = 0; t < 4; ++t) {
        EXPECT_TRUE(contains(test::readFile(dir.file("job/logs/render-" + std::to_string(t) + ".out")),
                             "ALF_PROGRESS 100%"))
            << t;
        EXPECT_TRUE(contains(test::readFile(dir.file("job/logs/render-" + std::to_string(t) + ".jsonl")),
                             "\"event\":\"summary\""))
            << t;
    }
    std::printf("[ slurm    ] 8 frames in 4 tasks: submit to done %.1f s\n", seconds);
}

void fourTileFrame(const test::SlurmTestCluster& cluster) {
    test::CliScratch dir;
    const std::string sample = dir.file("sample_cloud.vdb");
    ASSERT_EQ(std::system((q(VDBMARCH_MAKE_SAMPLE) + " " + q(sample) + " >/dev/null").c_str()), 0);
    const std::string render = "render " + q(sample) + " --res 160x90";
    ASSERT_EQ(test::runCli(render + " -o " + q(dir.file("local.exr"))), 0);
    const auto start = std::chrono::steady_clock::now();
    const auto ids =
        submitAndWait(cluster, "--tiles 4 --job-dir " + q(dir.file("job")) + " -- " + render + " -o " + q(dir.file("farm.exr")));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_EQ(ids.size(), 2u) << "a render and a merge job";
    const test::RawExr farm = test::readRawExr(dir.file("farm.exr")), local = test::readRawExr(dir.file("local.exr"));
    ASSERT_TRUE(farm.ok) << cluster.logs();
    EXPECT_EQ(farm.pixels, local.pixels);
    EXPECT_EQ(farm.scene, local.scene);
    EXPECT_EQ(farm.width, 160);
    EXPECT_TRUE(std::filesystem::exists(dir.file("job/tiles/tile3of4.exr")));
    std::printf("[ slurm    ] 4 tiles + merge: submit to done %.1f s\n", seconds);
}

void resumedTask(const test::SlurmTestCluster& cluster) {
    test::CliScratch dir;
    for (int f = 1; f <= 3; ++f) test::writeMovingBlob(dir.file("b." + std::to_string(f) + ".vdb"), f);
    const std::string render = "render " + q(dir.file("b.$F.vdb")) + " --res 48x27";
    ASSERT_EQ(test::runCli(render + " -o " + q(dir.file("o.####.exr")) + " --frames 1-2"), 0);
    const auto inode = std::filesystem::last_write_time(frameName(dir, "o", 1));
    submitAndWait(cluster, "--frames 1-3 --chunk 3 --job-dir " + q(dir.file("job")) + " -- " + render + " -o " +
                  q(dir.file("o.####.exr")));
    EXPECT_EQ(std::filesystem::last_write_time(frameName(dir, "o", 1)), inode) << "skipped, not rendered again";
    EXPECT_TRUE(test::readRawExr(frameName(dir, "o", 3)).ok);
    EXPECT_TRUE(contains(test::readFile(dir.file("job/logs/render-0.jsonl")), "\"status\":\"skipped\""));
}

// One cluster for the three (a second slurmd on the node would be a second cluster's).
TEST(SlurmCluster, SequencesTilesAndResumedTasksEqualTheLocalRender) {
    const std::string whyNot = test::SlurmTestCluster::unavailable();
    if (!whyNot.empty()) GTEST_SKIP() << whyNot;
    const auto start = std::chrono::steady_clock::now();
    test::SlurmTestCluster cluster;  // a machine with the tools and root that cannot start one fails here
    std::printf("[ slurm    ] cluster up in %.1f s\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    {
        SCOPED_TRACE("8-frame sequence");
        eightFrameSequence(cluster);
    }
    {
        SCOPED_TRACE("4-tile frame");
        fourTileFrame(cluster);
    }
    {
        SCOPED_TRACE("resumed task");
        resumedTask(cluster);
    }
}

// Plan checks: no cluster needed, so they run everywhere.
TEST(SlurmSubmitPlan, RefusesWhatEachTaskSetsItself) {
    test::CliScratch dir;
    const std::string job = " --job-dir " + q(dir.file("job")) + " --dry-run -- ";
    struct Case {
        std::string args;
        std::string says;
    };
    const std::vector<Case> cases = {
        {job + "info x.vdb", "give the render command after --"},
        {job + "render x.vdb", "no -o"},
        {job + "render x.vdb -o 'o.####.exr'", "give --frames"},
        {job + "render x.vdb -o o.exr --tile 0/2", "cannot take --tile"},
        {job + "render x.vdb -o o.exr --log-file=l", "cannot take --log-file"},
        {" --tiles 2" + job + "render x.vdb -o o.exr --preview p.png", "tiles have no preview"},
        {" --tiles 2" + job + "render x.vdb -o o.exr --deep d.exr", "merge joins flat tiles only"},
        {" --chunk 0" + job + "render x.vdb -o o.exr", "--chunk"},
        {job + "render x.vdb -o 'o.####.exr' --frames 3-1", "--frames '3-1'"},
        {" --job-name 'a b'" + job + "render x.vdb -o o.exr", "--job-name 'a b'"},
        {" --frames 1-100000 --tiles 4" + job + "render x.vdb -o 'o.####.exr'", "400000 tasks"},
    };
    for (const Case& c : cases) {
        std::string err;
        EXPECT_EQ(test::runCli("submit" + c.args, nullptr, &err), 2) << c.args;
        EXPECT_TRUE(test::isOneErrorLine(err)) << c.args;
        EXPECT_TRUE(contains(err, c.says)) << c.args << "\n" << err;
    }
}

TEST(SlurmSubmitPlan, ScriptsHaveOneCasePerTask) {
    test::CliScratch dir;
    std::string out, err;
    ASSERT_EQ(test::runCli("submit --frames 1-10 --chunk 3 --tiles 2 --job-dir " + q(dir.file("job")) +
                               " --dry-run -- render 'in.$F4.vdb' -o 'out/o.####.exr' --spp 4",
                           &out, &err),
              0)
        << err;
    const std::string render = test::readFile(dir.file("job/render.sbatch"));
    const std::string merge = test::readFile(dir.file("job/merge.sbatch"));
    EXPECT_TRUE(contains(render, "\n19) exec ")) << render;  // 10 frames x 2 tiles (chunks are per frame)
    EXPECT_FALSE(contains(render, "\n20) ")) << render;
    EXPECT_TRUE(contains(render, "--tile 1/2 --frames 10 --skip-existing")) << render;
    EXPECT_TRUE(contains(render, "'--spp' '4' --framing 1 -o")) << "every task frames on the first frame: " << render;
    EXPECT_TRUE(contains(render, "'in.$F4.vdb'")) << "quoted, so the shell leaves $F4 to vdbmarch: " << render;
    EXPECT_TRUE(contains(merge, "\n9) exec ")) << merge;
    EXPECT_FALSE(contains(merge, "\n10) ")) << merge;
    EXPECT_TRUE(contains(merge, "/tiles/f10.tile0of2.exr'")) << merge;
    EXPECT_TRUE(contains(merge, "-o 'out/o.0010.exr'")) << merge;
    EXPECT_TRUE(contains(out, "render.sbatch") && contains(out, "merge.sbatch")) << out;
    // The field in a folder of -o: each frame's tiles are still its own.
    ASSERT_EQ(test::runCli("submit --frames 1-2 --tiles 2 --job-dir " + q(dir.file("job2")) +
                           " --dry-run -- render 'in.$F4.vdb' -o 'shots/$F4/beauty.exr'"),
              0);
    const std::string merge2 = test::readFile(dir.file("job2/merge.sbatch"));
    EXPECT_TRUE(contains(merge2, "f1.tile1of2.exr' -o 'shots/0001/beauty.exr'")) << merge2;
    EXPECT_TRUE(contains(merge2, "f2.tile1of2.exr' -o 'shots/0002/beauty.exr'")) << merge2;
}

}  // namespace
}  // namespace vdbmarch
