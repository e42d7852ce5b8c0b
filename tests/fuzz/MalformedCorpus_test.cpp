/// @file MalformedCorpus_test.cpp
/// A seeded corpus of malformed variants of every file in ../shared/data/vdb: truncations
/// at many offsets, bit flips and byte overwrites at random offsets, zeroed ranges, and
/// integer fields of the header and of each grid's stream set to huge, negative or zero
/// values. `vdbmarch info` and a 16x12 render run on each, under a timeout: every run ends
/// as exit 0 (the variant is still valid) or exit 3 with one line, never a signal, a
/// hang or a stray library line, and leaves nothing behind in the output folder. The
/// multi-grid Blender cache is rendered a second time with its emission, temperature and
/// colour grids (model.md §8).
/// 55 variants per file (550 in all) in the release build; 12 per file under ASan, whose
/// runs cost about 5x more (docs/testing.md). Each file converted to a .nvdb by NanoVDB's
/// nanovdb_convert gets 22 variants of its own (11 under ASan): model.md §11's reader.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "fuzz/FuzzTestSupport.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/io/nanovdb/NvdbFile.h"
#include "vdbmarch/pipeline/io/openvdb/VdbLayout.h"
#include "support/SharedData.h"

namespace {

using namespace vdbmarch::test;
namespace fs = std::filesystem;

std::string sNvdbPath;  // the .nvdb the current case converted (fieldOffsets reads its layout)

/// Every file twice: as it is, and as NanoVDB's nanovdb_convert writes it (model.md §11),
/// with a full checksum, alternately uncompressed and blosc-compressed.
struct CorpusFile {
    std::string name;
    bool nvdb = false;
};
void PrintTo(const CorpusFile& f, std::ostream* os) { *os << f.name << (f.nvdb ? " as .nvdb" : ""); }

#if VDBMARCH_BINARY_SANITIZED
constexpr int kVariantsPerFile = 12;
constexpr int kNvdbVariantsPerFile = 11;
#else
constexpr int kVariantsPerFile = 55;
constexpr int kNvdbVariantsPerFile = 22;
#endif

struct Variant {
    std::string kind;
    std::string bytes;
};

/// Offsets of the fields an edit of the structure would hit: the file header, and the
/// first bytes of each grid's stream (compression, metadata count, names, sizes, map).
std::vector<std::size_t> fieldOffsets(const std::string& bytes, bool nvdb) {
    std::vector<std::size_t> at;
    for (std::size_t o = 8; o < std::min<std::size_t>(bytes.size(), 256); o += 4) at.push_back(o);
    if (nvdb) {
        // A .nvdb's grid buffers begin with the grid, tree and root headers (sizes, offsets, counts).
        try {
            for (const auto& g : vdbmarch::readNvdbLayout(sNvdbPath).grids)
                for (std::size_t o = 0; o < 1024 && g.offset + o + 8 <= bytes.size(); o += 4) at.push_back(g.offset + o);
        } catch (const vdbmarch::Error&) {
        }
        return at;
    }
    try {
        const vdbmarch::VdbLayout layout = vdbmarch::checkVdbBytes("corpus", bytes.data(), bytes.size());
        for (const auto& g : layout.grids)
            for (std::size_t o = 0; o < 1024 && g.streamStart + o + 8 <= bytes.size(); o += 4) at.push_back(g.streamStart + o);
    } catch (const vdbmarch::Error&) {
    }
    return at;
}

std::vector<Variant> makeVariants(const std::string& src, std::uint64_t seed, int count, bool nvdb) {
    std::mt19937_64 rng(seed);
    auto below = [&](std::size_t n) { return n == 0 ? 0 : std::size_t(rng() % n); };
    const std::size_t n = src.size();
    const std::vector<std::size_t> fields = fieldOffsets(src, nvdb);
    std::vector<Variant> out;
    // Mix per 11 variants: 2 truncations, 2 bit-flip sets, 2 overwrites, 2 zeroed ranges, 3 fields.
    for (int i = 0; out.size() < std::size_t(count); ++i) {
        Variant v;
        v.bytes = src;
        switch (i % 11) {
            case 0:
            case 1: {  // truncation: evenly spread plus random
                const std::size_t at = i % 2 == 0 ? (n * std::size_t(i / 11 + 1)) / std::size_t(count / 11 + 2)
                                                  : below(n);
                v.kind = "truncated at " + std::to_string(at);
                v.bytes.resize(at);
                break;
            }
            case 2:
            case 3: {
                const int flips = 1 + int(below(8));
                v.kind = std::to_string(flips) + " bit flips";
                for (int k = 0; k < flips; ++k) v.bytes[below(n)] ^= char(1u << below(8));
                break;
            }
            case 4:
            case 5: {
                const std::size_t at = below(n), len = std::min<std::size_t>(1 + below(8), n - at);
                v.kind = "overwrite " + std::to_string(len) + " bytes at " + std::to_string(at);
                for (std::size_t k = 0; k < len; ++k) v.bytes[at + k] = char(rng());
                break;
            }
            case 6:
            case 7: {
                const std::size_t len = 16 + below(4096), at = below(n > len ? n - len : 1);
                v.kind = "zeroed [" + std::to_string(at) + ", +" + std::to_string(len) + ")";
                std::fill(v.bytes.begin() + std::ptrdiff_t(at), v.bytes.begin() + std::ptrdiff_t(std::min(n, at + len)), '\0');
                break;
            }
            default: {
                static const std::int64_t values[] = {-1, 0, 0x7fffffff, 0x80000000LL, 0xffffffffLL, std::int64_t(1) << 40,
                                                      INT64_MIN, -168};
                const std::size_t at = fields.empty() ? below(n) : fields[below(fields.size())];
                const std::int64_t value = values[below(sizeof values / sizeof values[0])];
                const bool wide = below(2) == 1 && at + 8 <= n;
                v.kind = "field at " + std::to_string(at) + " = " + std::to_string(value) + (wide ? " (int64)" : " (int32)");
                if (at + 4 > n) break;
                if (wide) {
                    std::memcpy(&v.bytes[at], &value, 8);
                } else {
                    const auto v32 = std::uint32_t(value);
                    std::memcpy(&v.bytes[at], &v32, 4);
                }
                break;
            }
        }
        out.push_back(std::move(v));
    }
    return out;
}

std::vector<CorpusFile> sharedFiles() {
    std::vector<CorpusFile> files;
    if (fs::is_directory(VDBMARCH_SHARED_VDB_DIR))
        for (const auto& e : fs::directory_iterator(VDBMARCH_SHARED_VDB_DIR))
            if (e.path().extension() == ".vdb")
                for (const bool nvdb : {false, true}) files.push_back({e.path().filename().string(), nvdb});
    std::sort(files.begin(), files.end(), [](const CorpusFile& a, const CorpusFile& b) {
        return a.name != b.name ? a.name < b.name : a.nvdb < b.nvdb;
    });
    if (files.empty()) files.push_back({});  // one case that skips
    return files;
}

class MalformedCorpus : public ::testing::TestWithParam<CorpusFile> {};

/// The bytes of the case's file (a .nvdb converted into `dir`).
std::string sourceBytes(const CorpusFile& f, const CliScratch& dir) {
    if (!f.nvdb) return readFile(sharedVdb(f.name));
    sNvdbPath = dir.file("src.nvdb");
    const bool blosc = std::hash<std::string>{}(f.name) % 2 == 1;
    const std::string cmd = std::string("nanovdb_convert -f -c full ") + (blosc ? "-b " : "") + "'" +
                            sharedVdb(f.name) + "' '" + sNvdbPath + "' >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return readFile(sNvdbPath);
}

TEST_P(MalformedCorpus, InfoAndRenderEndAsExit0Or3WithOneLine) {
    const CorpusFile& file = GetParam();
    if (file.name.empty()) VDBMARCH_SKIP_WITHOUT_SHARED() << "shared data folder not found: " << VDBMARCH_SHARED_VDB_DIR;
    CliScratch source;
    const std::string src = sourceBytes(file, source);
    ASSERT_FALSE(src.empty());
    const std::uint64_t seed = std::hash<std::string>{}(file.name) ^ (file.nvdb ? 0x4e56 : 0x5eed);
    const int count = file.nvdb ? kNvdbVariantsPerFile : kVariantsPerFile;
    const std::vector<Variant> variants = makeVariants(src, seed, count, file.nvdb);
    int valid = 0, refused = 0, truncations = 0;
    for (std::size_t i = 0; i < variants.size(); ++i) {
        const Variant& v = variants[i];
        SCOPED_TRACE("variant " + std::to_string(i) + ": " + v.kind);
        CliScratch in, out;
        const std::string path = in.file(file.nvdb ? "v.nvdb" : "v.vdb");
        writeFile(path, v.bytes);
        const HostileRun info = runHostile({"info", path}, 30);
        ASSERT_TRUE(endsCleanly(info));
        const std::string exr = out.file("v.exr");
        const HostileRun render = runHostile({"render", path, "-o", exr, "--res", "16x12"}, 60);
        ASSERT_TRUE(endsCleanly(render));
        if (render.code == 0) {
            EXPECT_TRUE(fs::exists(exr));
            fs::remove(exr);
        }
        // A multi-grid cache read with its fire and colour grids (model.md §8): every grid
        // read goes through the same hardening.
        if (file.name.rfind("blender", 0) == 0) {
            const HostileRun fire = runHostile({"render", path, "-o", exr, "--res", "16x12", "--emission-grid", "emission",
                                                "--temperature-grid", "temperature", "--color-grid",
                                                "color_r,color_g,color_b"},
                                               60);
            ASSERT_TRUE(endsCleanly(fire));
            if (fire.code == 0) fs::remove(exr);
        }
        std::size_t left = 0;
        for (const auto& e : fs::directory_iterator(out.path())) left += e.is_regular_file() || e.is_directory();
        EXPECT_EQ(left, 0u) << "files left in the output folder";
        // Refused: by the render (which reads only the grids it renders), by info, or by
        // info for one of the grids it lists (a warning: the file's other grids still read).
        const bool gridRefused = info.err.find("cannot be read") != std::string::npos;
        (info.code == 0 && render.code == 0 && !gridRefused ? valid : refused) += 1;
        // A file cut short is never a valid file: every truncation is refused, by both.
        if (v.kind.rfind("truncated", 0) == 0) {
            ++truncations;
            EXPECT_EQ(info.code, 3);
            EXPECT_EQ(render.code, 3);
        }
    }
    // The count is the corpus's: 2 truncations in every 11 variants, all refused; and the
    // edits refuse more than the truncations alone (the guard sees more than the file size).
    EXPECT_EQ(truncations, 2 * (count / 11) + std::min(2, count % 11));
    EXPECT_GT(refused, truncations);
    std::cout << file.name << (file.nvdb ? " (.nvdb)" : "") << ": " << variants.size() << " variants, " << valid
              << " still valid, " << refused << " refused\n";
    RecordProperty("variants", int(variants.size()));
    RecordProperty("refused", refused);
}

INSTANTIATE_TEST_SUITE_P(SharedFiles, MalformedCorpus, ::testing::ValuesIn(sharedFiles()),
                         [](const ::testing::TestParamInfo<CorpusFile>& i) {
                             const std::string& n = i.param.name;
                             std::string s = n.empty() ? "none" : n.substr(0, n.find('.')) + (i.param.nvdb ? "_nvdb" : "");
                             for (char& c : s)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return s;
                         });

}  // namespace
