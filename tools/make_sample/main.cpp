// vdbmarch_make_sample: writes the deterministic cumulus-like fog volume that the docs,
// examples and benchmarks render, so the repository needs no binary sample checked in.
#include "vdbmarch/core/openvdb/Grids.h"
#include <openvdb/tools/Prune.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr double kVoxelSize = 0.05;
// Index box searched for cloud (192 x 128 x 128 voxels, a margin around the ~160 x 100 x
// 100 cloud); the transform centres it on the origin.
const openvdb::Coord kDomainMin(0, 0, 0), kDomainMax(191, 127, 127);

std::uint32_t hash(std::uint32_t x) {
    // A 32-bit integer finaliser: every input bit affects every output bit.
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

float unitHash(std::uint32_t seed, std::int32_t i, std::int32_t j, std::int32_t k) {
    std::uint32_t h = hash(seed ^ 0x9e3779b9U);
    h = hash(h ^ static_cast<std::uint32_t>(i));
    h = hash(h ^ static_cast<std::uint32_t>(j));
    h = hash(h ^ static_cast<std::uint32_t>(k));
    return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);  // [0, 1)
}

float fade(float t) { return t * t * t * (t * (t * 6 - 15) + 10); }  // C2 at lattice points
float lerp(float a, float b, float t) { return a + (b - a) * t; }

// Value noise in [0, 1): random lattice values blended with a C2 fade.
float valueNoise(std::uint32_t seed, float x, float y, float z) {
    const float fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
    const auto i = static_cast<std::int32_t>(fx), j = static_cast<std::int32_t>(fy),
               k = static_cast<std::int32_t>(fz);
    const float u = fade(x - fx), v = fade(y - fy), w = fade(z - fz);
    float c[2][2];
    for (int dj = 0; dj < 2; ++dj) {
        for (int dk = 0; dk < 2; ++dk) {
            c[dj][dk] = lerp(unitHash(seed, i, j + dj, k + dk),
                             unitHash(seed, i + 1, j + dj, k + dk), u);
        }
    }
    return lerp(lerp(c[0][0], c[1][0], v), lerp(c[0][1], c[1][1], v), w);
}

// Four octaves, roughly in [0, 1); octaves get their own seeds so they don't align.
float fbm(std::uint32_t seed, float x, float y, float z) {
    float sum = 0, amplitude = 0.5f, norm = 0;
    for (int octave = 0; octave < 4; ++octave) {
        sum += amplitude * valueNoise(seed + 101U * octave, x, y, z);
        norm += amplitude;
        x = x * 2.03f + 17.1f;  // non-integer lacunarity hides the lattice
        y = y * 2.03f + 3.7f;
        z = z * 2.03f + 11.3f;
        amplitude *= 0.5f;
    }
    return sum / norm;
}

float smoothstep(float e0, float e1, float x) {
    const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3 - 2 * t);
}

struct Puff {
    openvdb::Vec3f centre;
    float radius;
};

// Big puffs along a common base, smaller ones on top: a cumulus silhouette.
std::vector<Puff> makePuffs(std::uint32_t seed) {
    std::vector<Puff> puffs;
    for (int n = 0; n < 12; ++n) {
        const bool top = n >= 7;
        const float t = top ? (n - 7 + 0.5f) / 5.0f : (n + 0.5f) / 7.0f;
        const float jx = unitHash(seed, n, 1, 0) - 0.5f, jy = unitHash(seed, n, 2, 0) - 0.5f,
                    jz = unitHash(seed, n, 3, 0) - 0.5f, jr = unitHash(seed, n, 4, 0);
        const float span = top ? 4.2f : 5.8f;
        const float radius = top ? 1.2f + 0.3f * jr : 1.5f + 0.3f * jr;
        const float y = top ? 0.85f + 0.4f * jy : -0.5f + 0.2f * jy;
        puffs.push_back({{(t - 0.5f) * span + 0.4f * jx, y, 2.2f * jz}, radius});
    }
    return puffs;
}

// `time` animates the cloud for sequences (--frame): wind carries the detail noise along
// +x and the puffs swell and settle; time 0 is the still sample.
float cloudDensity(const std::vector<Puff>& puffs, std::uint32_t seed, const openvdb::Vec3f& p, float time) {
    // Smooth union: summed compact bumps blend where puffs overlap instead of creasing.
    float field = 0;
    for (const Puff& puff : puffs) {
        const float r = puff.radius * (1.0f + 0.06f * (std::sin(2.0f * time + puff.centre.x()) - std::sin(puff.centre.x())));
        const float q = (p - puff.centre).lengthSqr() / (r * r);
        if (q < 1) field += (1 - q) * (1 - q);
    }
    if (field <= 0) return 0;  // far from every puff, noise can't reach: stay empty
    const float detail = fbm(seed, (p.x() - 1.5f * time) * 1.6f, (p.y() - 0.25f * time) * 1.6f, p.z() * 1.6f);
    // Erode the edges with noise, then flatten the underside (condensation level).
    float f = field + 0.5f * (detail - 0.5f) - 0.15f;
    f *= smoothstep(-2.05f, -1.6f, p.y());
    return smoothstep(0.0f, 0.35f, f);
}

// A pyro plume for --fire: a burning core at the base (flame, hot), smoke that thickens and
// cools as it rises, Houdini's grid names. Returns density, temperature (1 = 1000 K at the
// default scale) and flame at world point p.
struct Pyro {
    float density, temperature, flame;
};

Pyro plume(std::uint32_t seed, const openvdb::Vec3f& p) {
    const float h = (p.y() + 2.0f) / 4.0f;  // 0 at the base, 1 at the top
    if (h < 0 || h > 1) return {0, 0, 0};
    const float swirl = fbm(seed + 7U, p.x() * 1.3f, p.y() * 1.3f - 0.5f, p.z() * 1.3f) - 0.5f;
    const float r = std::sqrt(p.x() * p.x() + p.z() * p.z()) + 0.6f * swirl;
    const float radius = 0.45f + 0.9f * h;
    const float detail = fbm(seed, p.x() * 2.2f, p.y() * 2.2f, p.z() * 2.2f);
    const float body = smoothstep(radius, radius * 0.55f, r) * smoothstep(0.0f, 0.06f, h);
    const float core = smoothstep(0.5f * (1.0f - h), 0.05f, r) * smoothstep(0.75f, 0.1f, h);
    const float flame = std::max(0.0f, core * (0.4f + 1.2f * (detail - 0.3f)));
    const float smoke = body * smoothstep(0.05f, 0.6f, h) * (0.3f + 0.9f * detail);
    return {smoke, body > 0 || flame > 0 ? 0.8f + 2.2f * flame + 0.6f * core : 0.0f, flame};
}

/// --fire: the plume as three grids of one transform (only where each is non-zero).
void fillFire(openvdb::FloatGrid& density, openvdb::FloatGrid& temperature, openvdb::FloatGrid& flame,
              std::uint32_t seed) {
    const openvdb::math::Transform& xform = density.transform();
    auto d = density.getAccessor(), t = temperature.getAccessor(), f = flame.getAccessor();
    for (openvdb::Coord ijk(0); ijk.x() < 112; ++ijk.x())
        for (ijk.y() = 0; ijk.y() < 96; ++ijk.y())
            for (ijk.z() = 0; ijk.z() < 112; ++ijk.z()) {
                const Pyro v = plume(seed, openvdb::Vec3f(xform.indexToWorld(ijk)));
                if (v.density > 0) d.setValue(ijk, v.density);
                if (v.temperature > 0) t.setValue(ijk, v.temperature);
                if (v.flame > 0) f.setValue(ijk, v.flame);
            }
}

int usage(const char* message) {
    std::fprintf(stderr, "vdbmarch_make_sample: %s\nusage: vdbmarch_make_sample OUT.vdb [--seed N] [--frame F] [--dense N | --scatter N | --fire [--no-smoke]]\n",
                 message);
    return 2;
}

struct Args {
    std::string out;
    std::uint32_t seed = 1;
    int dense = 0, scatter = 0;
    bool fire = false, noSmoke = false;
    float time = 0;
};

/// An integer option's value in [lo, hi]; false (after the usage line) when it is not one.
bool intValue(int argc, char** argv, int& a, long lo, long hi, long& v) {
    const std::string flag = argv[a];
    if (a + 1 >= argc) {
        usage((flag + " needs a value").c_str());
        return false;
    }
    char* end = nullptr;
    v = std::strtol(argv[++a], &end, 10);
    if (!*end && end != argv[a] && v >= lo && v <= hi) return true;
    usage((flag + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]").c_str());
    return false;
}

/// Parses argv into `args`; returns an exit code to stop with (0 after --help), or -1.
int parseArgs(int argc, char** argv, Args& args) {
    for (int a = 1; a < argc; ++a) {
        const std::string arg = argv[a];
        long v = 0;
        if (arg == "-h" || arg == "--help") {
            std::printf("usage: vdbmarch_make_sample OUT.vdb [--seed N] [--frame F] [--dense N | --scatter N | --fire [--no-smoke]]\n"
                        "Writes a deterministic cloud-like fog volume grid 'density' "
                        "(voxel size %g, seed default 1).\n"
                        "--frame F animates the cloud: frame F of a 24 fps sequence (wind, billowing)\n"
                        "--dense N writes instead a fully active N^3 block of noisy density\n"
                        "(the dense benchmark case; 1 world unit across).\n"
                        "--scatter N writes instead N small puffs strewn through a 16-unit cube\n"
                        "(the sparse benchmark case: well under 1%% of its box active).\n"
                        "--fire writes instead a pyro plume as Houdini names it: grids 'density',\n"
                        "'temperature' (1 = 1000 K at the default scale) and 'flame' (docs/scene.md, Fire);\n"
                        "--no-smoke leaves its 'density' empty: a simulation's first frames, flame\n"
                        "before smoke (model.md section 8: the fire renders alone).\n",
                        kVoxelSize);
            return 0;
        }
        if (arg == "--fire") {
            args.fire = true;
        } else if (arg == "--no-smoke") {
            args.noSmoke = true;
        } else if (arg == "--dense") {
            if (!intValue(argc, argv, a, 2, 1024, v)) return 2;
            args.dense = int(v);
        } else if (arg == "--scatter") {
            if (!intValue(argc, argv, a, 1, 10000, v)) return 2;
            args.scatter = int(v);
        } else if (arg == "--frame") {
            if (!intValue(argc, argv, a, 0, 100000, v)) return 2;
            args.time = float(v) / 24.0f;
        } else if (arg == "--seed") {
            if (a + 1 >= argc) return usage("--seed needs a value");
            char* end = nullptr;
            errno = 0;
            const unsigned long long s = std::strtoull(argv[++a], &end, 10);
            if (errno || *end || end == argv[a] || argv[a][0] == '-' || s > 0xffffffffULL) {
                return usage("--seed must be an integer in [0, 4294967295]");
            }
            args.seed = static_cast<std::uint32_t>(s);
        } else if (!arg.empty() && arg[0] == '-') {
            return usage(("unknown option '" + arg + "'").c_str());
        } else if (args.out.empty()) {
            args.out = arg;
        } else {
            return usage("only one output file may be given");
        }
    }
    if (args.out.empty()) return usage("missing OUT.vdb");
    if (args.noSmoke && !args.fire) return usage("--no-smoke needs --fire");
    return -1;
}

/// Every voxel active: the case where the dense DDA is the better traversal.
void fillDense(openvdb::FloatGrid& grid, int dense, std::uint32_t seed) {
    openvdb::FloatGrid::Accessor acc = grid.getAccessor();
    for (openvdb::Coord ijk(0); ijk.x() < dense; ++ijk.x())
        for (ijk.y() = 0; ijk.y() < dense; ++ijk.y())
            for (ijk.z() = 0; ijk.z() < dense; ++ijk.z()) {
                const openvdb::Vec3f p = openvdb::Vec3f(ijk.asVec3s()) * (8.0f / dense);
                acc.setValue(ijk, 0.05f + 0.95f * fbm(seed, p.x(), p.y(), p.z()));
            }
}

/// Small noisy puffs far apart: almost all of the box is empty space.
void fillScatter(openvdb::FloatGrid& grid, int scatter, std::uint32_t seed) {
    const openvdb::math::Transform& xform = grid.transform();
    openvdb::FloatGrid::Accessor acc = grid.getAccessor();
    const float radius = 0.3f, side = 16.0f;
    for (int n = 0; n < scatter; ++n) {
        const openvdb::Vec3f c((unitHash(seed, n, 11, 0) - 0.5f) * side, (unitHash(seed, n, 12, 0) - 0.5f) * side,
                               (unitHash(seed, n, 13, 0) - 0.5f) * side);
        const openvdb::Coord lo = xform.worldToIndexCellCentered(c - openvdb::Vec3d(radius));
        const openvdb::Coord hi = xform.worldToIndexCellCentered(c + openvdb::Vec3d(radius));
        for (openvdb::Coord ijk = lo; ijk.x() <= hi.x(); ++ijk.x())
            for (ijk.y() = lo.y(); ijk.y() <= hi.y(); ++ijk.y())
                for (ijk.z() = lo.z(); ijk.z() <= hi.z(); ++ijk.z()) {
                    const openvdb::Vec3f p(xform.indexToWorld(ijk));
                    const float q = (p - c).lengthSqr() / (radius * radius);
                    if (q >= 1) continue;
                    const float d = (1 - q) * (0.4f + 0.6f * fbm(seed, p.x() * 4, p.y() * 4, p.z() * 4));
                    if (d > acc.getValue(ijk)) acc.setValue(ijk, d);
                }
    }
}

/// The sample cloud at `time`: only cloud voxels are active.
void fillCloud(openvdb::FloatGrid& grid, std::uint32_t seed, float time) {
    const openvdb::math::Transform& xform = grid.transform();
    const std::vector<Puff> puffs = makePuffs(seed);
    openvdb::FloatGrid::Accessor acc = grid.getAccessor();
    for (openvdb::Coord ijk = kDomainMin; ijk.x() <= kDomainMax.x(); ++ijk.x()) {
        for (ijk.y() = kDomainMin.y(); ijk.y() <= kDomainMax.y(); ++ijk.y()) {
            for (ijk.z() = kDomainMin.z(); ijk.z() <= kDomainMax.z(); ++ijk.z()) {
                const openvdb::Vec3f p(xform.indexToWorld(ijk));
                const float d = cloudDensity(puffs, seed, p, time);
                if (d > 0) acc.setValue(ijk, d);
            }
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    Args args;
    if (const int code = parseArgs(argc, argv, args); code >= 0) return code;
    const std::string& out = args.out;
    const std::uint32_t seed = args.seed;

    const auto start = std::chrono::steady_clock::now();
    openvdb::initialize();
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(kVoxelSize);
    const openvdb::Vec3d halfExtent = (kDomainMax - kDomainMin).asVec3d() * kVoxelSize * 0.5;
    xform->postTranslate(-halfExtent);
    if (args.dense > 0) {
        xform = openvdb::math::Transform::createLinearTransform(1.0 / args.dense);
        xform->postTranslate(openvdb::Vec3d(-0.5));
    }
    grid->setTransform(xform);  // --fire sets its own below
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    grid->insertMeta("generator", openvdb::StringMetadata("vdbmarch_make_sample --seed " +
                                                          std::to_string(seed)));
    openvdb::GridPtrVec grids{grid};
    if (args.fire) {
        xform = openvdb::math::Transform::createLinearTransform(kVoxelSize);
        xform->postTranslate(openvdb::Vec3d(-2.8, -2.0, -2.8));
        grid->setTransform(xform);
        auto temperature = openvdb::FloatGrid::create(0.0f), flame = openvdb::FloatGrid::create(0.0f);
        for (auto& [g, name] : {std::pair{temperature, "temperature"}, std::pair{flame, "flame"}}) {
            g->setTransform(xform);
            g->setName(name);
            g->setGridClass(openvdb::GRID_FOG_VOLUME);
            grids.push_back(g);
        }
        fillFire(*grid, *temperature, *flame, seed);
        if (args.noSmoke) grid->clear();
        for (auto& g : grids) openvdb::tools::pruneInactive(openvdb::gridPtrCast<openvdb::FloatGrid>(g)->tree());
    } else if (args.dense > 0) {
        fillDense(*grid, args.dense, seed);
    } else if (args.scatter > 0) {
        fillScatter(*grid, args.scatter, seed);
    } else {
        fillCloud(*grid, seed, args.time);
    }
    openvdb::tools::pruneInactive(grid->tree());

    try {
        openvdb::io::File file(out);
        file.write(grids);  // default compression (Blosc or zip), full float precision
        file.close();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vdbmarch_make_sample: cannot write '%s': %s\n", out.c_str(), e.what());
        return 4;
    }

    const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
    const openvdb::BBoxd world = xform->indexToWorld(box);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::ostringstream boxText;
    boxText << box.min() << ".." << box.max() << " (" << box.dim() << ")";
    std::printf("wrote %s: grid 'density', %llu active voxels, index bbox %s, "
                "world bbox [%.3f %.3f %.3f]..[%.3f %.3f %.3f], seed %u, %.2f s\n",
                out.c_str(), static_cast<unsigned long long>(grid->activeVoxelCount()),
                boxText.str().c_str(), world.min().x(), world.min().y(), world.min().z(),
                world.max().x(), world.max().y(), world.max().z(), seed, seconds);
    return 0;
}
