/// @file SamePixelsOnEveryCpu_test.cpp
/// A frame is the same bits on every x86-64 CPU and for any thread count, so tiles
/// rendered on farm nodes of different CPUs merge without seams. The renderer's own code
/// is built for the x86-64 baseline with no fused multiply-add (CMakeLists.txt) and takes
/// its exponentials from core/ExpNeg.h; what could still change with the CPU is what
/// glibc picks at run time (libm's FMA and AVX variants). So each instruction-set level
/// is forced here through glibc's own tunable — x86-64-v4, v3, v2 and the baseline
/// masked off in turn, checked with the dynamic loader's diagnostics — and the frame,
/// with emission, blackbody, a chromatic σt, two lights and the light cache, must come
/// out bit for bit as at full speed, as it must for 1, 2, 3 and 7 threads. The renderer's
/// own SIMD steps (core/Lanes.h) are capped with each level: AVX-512, AVX2, the baseline.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "cli/ExrPixels.h"

namespace vdbmarch {
namespace {

/// glibc's hwcaps masks: each turns off the features of one more level; and the level of
/// the renderer's own SIMD steps (core/Lanes.h) capped to match.
struct Level {
    const char* name;
    const char* tunable;    // GLIBC_TUNABLES value; empty: the CPU as it is
    unsigned inactiveLevels;  // bits of dl_hwcaps_subdirs_active that must be 0 (v4 = 1, v3 = 2, v2 = 4)
    const char* simd;       // VDBMARCH_SIMD; empty: the widest the CPU runs
};
constexpr Level kLevels[] = {
    {"full speed", "", 0, ""},
    {"no x86-64-v4", "glibc.cpu.hwcaps=-AVX512F,-AVX512DQ,-AVX512CD,-AVX512BW,-AVX512VL", 1, "avx2"},
    {"no x86-64-v3", "glibc.cpu.hwcaps=-AVX512F,-AVX512DQ,-AVX512CD,-AVX512BW,-AVX512VL,-AVX2,-FMA,-BMI1,-BMI2,-LZCNT,-MOVBE", 3,
     "x86-64"},
    {"x86-64 baseline",
     "glibc.cpu.hwcaps=-AVX512F,-AVX512DQ,-AVX512CD,-AVX512BW,-AVX512VL,-AVX2,-FMA,-BMI1,-BMI2,-LZCNT,-MOVBE,-AVX,"
     "-F16C,-XSAVE,-SSE4_2,-SSE4_1,-SSSE3,-POPCNT,-CX16",
     7, "x86-64"},
};

/// Sets an environment variable for the children of this scope (empty: unset).
class ScopedEnv {
public:
    ScopedEnv(const char* name, const char* value) : mName(name) {
        if (const char* old = std::getenv(name)) mOld = old, mHad = true;
        if (*value) ::setenv(name, value, 1);
        else ::unsetenv(name);
    }
    ~ScopedEnv() { mHad ? ::setenv(mName, mOld.c_str(), 1) : ::unsetenv(mName); }

private:
    const char* mName;
    std::string mOld;
    bool mHad = false;
};

/// The glibc-hwcaps levels the dynamic loader finds active under the current tunables.
unsigned activeLevels() {
    FILE* p = ::popen("/lib64/ld-linux-x86-64.so.2 --list-diagnostics 2>/dev/null", "r");
    if (!p) return ~0u;
    char line[512];
    unsigned active = ~0u;
    while (std::fgets(line, sizeof line, p))
        if (std::strncmp(line, "dl_hwcaps_subdirs_active=", 25) == 0) active = unsigned(std::strtoul(line + 25, nullptr, 16));
    ::pclose(p);
    return active;
}

const std::string& plume() {
    static const std::string path = [] {
        const std::string p = test::tempDir() + "/cpu-plume.vdb";
        EXPECT_EQ(std::system((test::q(VDBMARCH_MAKE_SAMPLE) + " " + test::q(p) + " --fire >/dev/null").c_str()), 0);
        return p;
    }();
    return path;
}

/// The frames: with grid terms (one step at a time), and without (batched SIMD steps,
/// RayMarcher.h) with a chromatic and a grey σt, the light cache and exact shadow rays.
constexpr const char* kFrames[] = {
    " --emission-grid flame --emission-scale 6 --temperature-grid temperature --blackbody-mode physical"
    " --sigma-a 0.2,0.4,0.8 --light 0,1,0,1 --light -1,0.2,0.3,2 --light-cache on",
    " --sigma-a 0.2,0.4,0.8 --light 0,1,0,1 --light -1,0.2,0.3,2 --light-cache on",
    " --sigma-s 3 --light 0.3,1,0.2,1.5 --light-cache off",
};

std::vector<float> frame(int threads, std::string* err = nullptr) {
    std::vector<float> all;
    for (const char* f : kFrames) {
        const std::vector<float> one =
            test::renderRgb(test::q(plume()) + " --res 96x54 -v" + f + " --threads " + std::to_string(threads), err);
        all.insert(all.end(), one.begin(), one.end());
    }
    return all;
}

TEST(SamePixelsOnEveryCpu, EachInstructionSetLevelGivesTheSameBits) {
    const std::vector<float> reference = frame(2);
    double peak = 0;
    for (const float v : reference) peak = std::max(peak, double(v));
    ASSERT_GT(peak, 0.01) << "the frame is not black";
    for (const Level& level : kLevels) {
        SCOPED_TRACE(level.name);
        const ScopedEnv tunables("GLIBC_TUNABLES", level.tunable), simd("VDBMARCH_SIMD", level.simd);
        const unsigned active = activeLevels();
        ASSERT_NE(active, ~0u) << "the dynamic loader printed no diagnostics";
        EXPECT_EQ(active & level.inactiveLevels, 0u) << "the mask did not take: levels " << active << " active";
        std::string err;
        const std::vector<float> pixels = frame(2, &err);
        if (*level.simd) {
            EXPECT_NE(err.find(std::string("simd: ") + level.simd + " "), std::string::npos) << err;
        }
        ASSERT_EQ(pixels.size(), reference.size());
        EXPECT_EQ(0, std::memcmp(pixels.data(), reference.data(), pixels.size() * sizeof(float)));
    }
}

TEST(SamePixelsOnEveryCpu, AnyThreadCountGivesTheSameBits) {
    const std::vector<float> reference = frame(1);
    for (const int threads : {2, 3, 7}) {
        const std::vector<float> pixels = frame(threads);
        ASSERT_EQ(pixels.size(), reference.size());
        EXPECT_EQ(0, std::memcmp(pixels.data(), reference.data(), pixels.size() * sizeof(float))) << threads << " threads";
    }
}

}  // namespace
}  // namespace vdbmarch
