/// @file DistinctOutputs_test.cpp
/// Every file a run writes is a file of its own (issue #23 item 1): two outputs that are
/// one file, by any spelling of the path (`./`, `.//`, `sub/..`, `../DIR/`, absolute, a
/// symbolic link) or by inode (a hard link), and an output that is an input, are exit 2
/// before any work, naming both, with the files already there untouched. In sequences
/// every frame's outputs count, and the log file is checked before it is opened.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "cli/guard/GuardTestSupport.h"

namespace vdbmarch {
namespace {

using test::CliRun;
using test::q;
namespace fs = std::filesystem;

/// The box, and an image already at `o.exr` whose bytes no refused run may change.
struct Outputs : test::GuardBox {
    std::string image = dir.file("o.exr");
    std::string bytes;
    Outputs() {
        fs::create_directory(dir.file("sub"));
        const CliRun r = run("-o o.exr");
        EXPECT_EQ(r.code, 0) << r.err;
        bytes = test::readFile(image);
    }
    /// The render from inside the folder, so relative spellings are the user's.
    CliRun run(const std::string& flags, const std::string& res = "32x24") const {
        return test::runIn(dir.path(), render(flags, res));
    }
    ::testing::AssertionResult untouched() const {
        if (test::readFile(image) != bytes) return ::testing::AssertionFailure() << "o.exr changed";
        for (const auto& e : fs::directory_iterator(dir.path()))
            if (e.path().filename().string().find("vdbmarch-") != std::string::npos)
                return ::testing::AssertionFailure() << "left " << e.path();
        return ::testing::AssertionSuccess();
    }
};

TEST(DistinctOutputs, EverySpellingOfOneFileIsRefusedBeforeAnyWork) {
    Outputs o;
    const std::string folder = fs::path(o.dir.path()).filename().string();
    ASSERT_EQ(::symlink("o.exr", o.dir.file("link.exr").c_str()), 0);
    ASSERT_EQ(::link(o.image.c_str(), o.dir.file("hard.exr").c_str()), 0);
    for (const std::string& deep : {std::string("./o.exr"), std::string(".//o.exr"), std::string("sub/../o.exr"),
                                    "../" + folder + "/o.exr", o.image, std::string("link.exr"),
                                    std::string("hard.exr"), std::string("sub/.././/o.exr")}) {
        // At a size whose render would take many seconds: the refusal comes first.
        const CliRun r = o.run("-o o.exr --deep " + q(deep), "4000x4000");
        EXPECT_TRUE(test::refusedWith(r, 2, {"--deep '" + deep + "'", "-o 'o.exr'", "same file"}, 10)) << deep;
        EXPECT_TRUE(o.untouched()) << deep;
    }
    // The hard link the other way round, and the preview and the log beside the image.
    EXPECT_TRUE(test::refusedWith(o.run("-o hard.exr --deep o.exr"), 2, {"--deep 'o.exr'", "-o 'hard.exr'"}));
    EXPECT_TRUE(test::refusedWith(o.run("-o o.exr --log-file ./o.exr"), 2, {"--log-file './o.exr'", "-o 'o.exr'"}));
    const CliRun json = o.run("-o o.exr --log-file hard.exr --log-format json");
    EXPECT_EQ(json.code, 2);  // a JSON log: the error event, then the summary
    EXPECT_TRUE(test::contains(json.err, "\"message\":\"--log-file 'hard.exr' is the same file as -o 'o.exr': every "
                                         "file a run writes must be a file of its own\"")) << json.err;
    ASSERT_EQ(::link(o.image.c_str(), o.dir.file("hard.png").c_str()), 0);
    EXPECT_TRUE(test::refusedWith(o.run("-o o.exr --preview hard.png"), 2, {"--preview 'hard.png'", "-o 'o.exr'"}));
    EXPECT_TRUE(o.untouched());
}

TEST(DistinctOutputs, NoOutputIsAnInput) {
    Outputs o;
    const std::string vdbBytes = test::readFile(o.vdb);
    EXPECT_TRUE(test::refusedWith(o.run("-o o.exr --log-file box.vdb"), 2, {"--log-file 'box.vdb'", "the input", "reads"}));
    test::writeFile(o.dir.file("shot.json"), "{}");
    EXPECT_TRUE(test::refusedWith(o.run("-o o.exr --scene shot.json --log-file ./shot.json"), 2,
                                  {"--log-file './shot.json'", "--scene"}));
    EXPECT_EQ(test::readFile(o.vdb), vdbBytes);
    EXPECT_EQ(test::readFile(o.dir.file("shot.json")), "{}");
    // The input a scene file names, a still and a frame of a sequence, and the OCIO config:
    // refused before the log opens, so nothing is appended to them.
    test::writeFile(o.dir.file("still.json"), R"({"vdb": "box.vdb"})");
    const CliRun still = test::runIn(o.dir.path(), "render --scene still.json -o o.exr --res 8x8 --log-file box.vdb");
    EXPECT_TRUE(test::refusedWith(still, 2, {"--log-file 'box.vdb'", "the input", "reads"}));
    fs::copy_file(o.vdb, o.dir.file("seq.0001.vdb"));
    test::writeFile(o.dir.file("seq.json"), R"({"vdb": "seq.####.vdb"})");
    const CliRun seq =
        test::runIn(o.dir.path(), "render --scene seq.json -o 'q.####.exr' --res 8x8 --log-file seq.0001.vdb");
    EXPECT_TRUE(test::refusedWith(seq, 2, {"--log-file 'seq.0001.vdb'", "frame 1", "the input", "reads"}));
    EXPECT_EQ(test::readFile(o.dir.file("seq.0001.vdb")), vdbBytes);
    test::writeFile(o.dir.file("my.ocio"), "ocio_profile_version: 2\n");
    EXPECT_TRUE(test::refusedWith(o.run("-o o.exr --ocio my.ocio --log-file ./my.ocio"), 2, {"--log-file", "--ocio"}));
    EXPECT_TRUE(test::refusedWith(test::runIn(o.dir.path(), o.render("-o o.exr --log-file my.ocio"), 65536, 120,
                                              "OCIO=my.ocio"),
                                  2, {"--log-file", "$OCIO"}));
    EXPECT_EQ(test::readFile(o.dir.file("my.ocio")), "ocio_profile_version: 2\n");
    EXPECT_EQ(test::readFile(o.vdb), vdbBytes);
    EXPECT_TRUE(o.untouched());
}

TEST(DistinctOutputs, EveryFrameOfASequenceCounts) {
    Outputs o;
    // Frame 1000 of o.####.exr and of o.###.exr is the one file o.1000.exr.
    EXPECT_TRUE(test::refusedWith(o.run("-o 'o.####.exr' --deep 'o.###.exr' --frames 999-1000"), 2,
                                  {"--deep (frame 1000) 'o.1000.exr'", "-o (frame 1000) 'o.1000.exr'"}));
    EXPECT_FALSE(fs::exists(o.dir.file("o.0999.exr"))) << "no frame is rendered before the check";
    // A log that is a frame's image: refused before the log is opened, so nothing is appended.
    test::writeFile(o.dir.file("o.0002.exr"), "an image");
    EXPECT_TRUE(test::refusedWith(o.run("-o 'o.####.exr' --frames 1-3 --log-file sub/../o.0002.exr"), 2,
                                  {"--log-file 'sub/../o.0002.exr'", "frame 2", "-o 'o.####.exr'"}));
    EXPECT_EQ(test::readFile(o.dir.file("o.0002.exr")), "an image");
    // Distinct patterns stay fine.
    const CliRun ok = o.run("-o 'o.####.exr' --deep 'd.####.exr' --frames 1-2");
    EXPECT_EQ(ok.code, 0) << ok.err;
    EXPECT_TRUE(fs::exists(o.dir.file("d.0002.exr")));
}

TEST(DistinctOutputs, MergeNeverWritesOverATile) {
    Outputs o;
    for (int i = 0; i < 2; ++i)
        ASSERT_EQ(o.run("-o t" + std::to_string(i) + ".exr --tile " + std::to_string(i) + "/2").code, 0);
    const std::string tile = test::readFile(o.dir.file("t1.exr"));
    const CliRun r = test::runGuarded("merge " + q(o.dir.file("t0.exr")) + " " + q(o.dir.file("t1.exr")) + " -o " +
                                          q(o.dir.path() + "/sub/../t1.exr"),
                                      30);
    EXPECT_TRUE(test::refusedWith(r, 2, {"merge -o", "tile", "t1.exr"}));
    EXPECT_EQ(test::readFile(o.dir.file("t1.exr")), tile);
}

}  // namespace
}  // namespace vdbmarch
