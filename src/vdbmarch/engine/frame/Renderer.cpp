#include "vdbmarch/engine/frame/Renderer.h"


#include <algorithm>
#include <chrono>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <fmt/format.h>

#include "vdbmarch/engine/EngineError.h"
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/nanovdb/NanoDensify.h"
#include "vdbmarch/engine/field/nanovdb/NanoField.h"
#include "vdbmarch/engine/field/openvdb/Densify.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/film/Camera.h"
#include "vdbmarch/engine/film/LayerPixel.h"
#include "vdbmarch/engine/film/StepSinks.h"
#include "vdbmarch/engine/frame/BrickFootprint.h"
#include "vdbmarch/engine/frame/FramePlan.h"
#include "vdbmarch/engine/frame/KernelChoice.h"
#include "vdbmarch/engine/frame/Tiles.h"
#include "vdbmarch/engine/frame/WorkerArena.h"
#include "vdbmarch/engine/medium/GridTerms.h"
#include "vdbmarch/engine/transmittance/LightCacheBuild.h"

namespace vdbmarch {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}


/// The light cache over `field`, its progress counted in shadow rays; the total grows
/// as each level of refinement plans its rays.
template <class FieldT>
void buildCache(const FieldT& field, const MarchParams& params, const RenderOptions& options,
                std::vector<BrickOrigin> bricks, const SparseLightCache::Settings& settings, SparseLightCache& cache) {
    ProgressMeter meter(options.progress, options.progressInterval, RenderProgress::Phase::LightCache,
                        bricks.size() * params.lights.size() * 8);
    std::uint64_t reported = 0;
    std::mutex reportedMutex;
    auto progress = [&](std::uint64_t done, std::uint64_t planned) {
        if (!meter.active()) return;
        meter.raiseTotal(planned);
        std::lock_guard<std::mutex> lock(reportedMutex);  // turn running totals into increments
        if (done > reported) {
            meter.add(done - reported);
            reported = done;
        }
    };
    buildLightCache(field, params, std::move(bricks), settings, progress, cache);
    meter.finish(std::max<std::uint64_t>(cache.stats().shadowRays, 1));
}

/// The tile loop of the frame's sink (StepSinks.h): layers of split terms, deep output, both, or neither.
template <class FieldT>
void renderTilesOf(const FieldT& field, const TileFrame& frame, Image& image, RenderStats& stats) {
    const bool layers = frame.options.layers.splitsTerms(), deep = bool(frame.options.deep);
    if (layers && deep) renderTilesWith<LayerDeepSink>(field, frame, image, stats);
    else if (layers) renderTilesWith<LayerSink>(field, frame, image, stats);
    else if (deep) renderTilesWith<DeepSink>(field, frame, image, stats);
    else renderTilesWith<NoSink>(field, frame, image, stats);
}

/// Builds the light cache if the plan has one, then renders the tiles with the kernel
/// the frame's choices name (KernelChoice.h).
template <class FieldT>
void renderFrame(const FieldT& field, const MarchParams& params, const Camera& camera, int spp, const FramePlan& plan,
                 const RenderOptions& options, std::vector<BrickOrigin>& bricks, RenderOutput& out) {
    SparseLightCache cache;
    bool cached = plan.lightCache;
    if (cached) {
        const auto start = std::chrono::steady_clock::now();
        SparseLightCache::Settings settings = plan.cacheSettings;
        workerArena(options.threads).execute([&] {
            // `auto`: the bricks the camera sees and their neighbours (BrickFootprint.h)
            // keep the frame-wide estimate of what a brick saves (planFrame built the cache
            // only where that pays for the coarsest level), the others save nothing; none
            // seen, no cache. (Each seen brick's own count as its E was measured and
            // dropped: it refined too few of the 995³ sphere's shell bricks, 1.13× slower
            // at 1080p.)
            if (settings.gated()) {
                const auto footprint = std::chrono::steady_clock::now();
                const std::vector<std::uint8_t> seen =
                    seenBricks(bricks, cameraSamplesPerBrick(field, params, camera, spp, bricks));
                out.stats.footprintSeconds = secondsSince(footprint);
                cached = false;
                settings.exactRaysOf.assign(bricks.size(), 0.0);
                for (std::size_t b = 0; b < bricks.size(); ++b)
                    if (seen[b]) {
                        settings.exactRaysOf[b] = settings.exactRaysPerBrick;
                        cached = true;
                    }
            }
            if (cached) buildCache(field, params, options, std::move(bricks), settings, cache);
        });
        out.stats.lightCacheSeconds = secondsSince(start);
        if (cached) out.stats.lightCache = cache.stats();
        else
            out.stats.lightCacheNote = fmt::format(
                "light cache not built (auto): the camera pre-pass (every {}th pixel, {:.3f} s) reached none of "
                "the medium's bricks",
                footprintStride(camera.width(), camera.height()), out.stats.lightCacheSeconds);
    }
    const auto start = std::chrono::steady_clock::now();
    const TileFrame frame{params, camera, spp, options, cached ? &cache : nullptr};
    renderTilesOf(field, frame, out.image, out.stats);
    out.stats.renderSeconds = secondsSince(start);
}

}  // namespace

void strata(int spp, int& rows, int& columns) {
    rows = 1;
    for (int a = 1; std::int64_t(a) * a <= spp; ++a)
        if (spp % a == 0) rows = a;
    columns = spp / rows;
}

/// The film of options.window: the beauty's channels and the layers'.
static Image filmFor(const Camera& camera, const RenderOptions& options, std::size_t lights) {
    for (const int l : options.layers.lights)
        if (l < 0 || std::size_t(l) >= lights)
            throw EngineError(ErrorKind::Usage, EngineProblem::LayerOfMissingLight,
                              "layer light" + std::to_string(l) + " asks for a light the scene does not have (it has " +
                                  std::to_string(lights) + ")");
    const PixelWindow window = options.window.resolve(camera.width(), camera.height());
    std::vector<std::string> channels = Image::beauty();
    for (std::string& c : options.layers.channels()) channels.push_back(std::move(c));
    return Image(window.x0, window.y0, window.width(), window.height(), camera.width(), camera.height(), channels);
}

/// model.md §1 rev 3: no medium (an empty density grid), so every ray sees the background
/// (T = 1: A = 0 over a background of 0, else an opaque background).
RenderOutput renderEmpty(RenderSettings& settings, const RenderOptions& options) {
    RenderOutput out;
    const Camera camera = Camera::resolveEmpty(settings.camera);
    out.worldToCamera = camera.worldToCamera();
    out.worldToNDC = camera.worldToNDC();
    out.image = filmFor(camera, options, settings.lights.size());
    const Rgb& bg = settings.background;
    // Every ray: T = 1, no term but the background.
    std::vector<float> pixel = {float(bg[0]), float(bg[1]), float(bg[2]), maxComponent(bg) > 0 ? 1.0f : 0.0f};
    pixel.resize(out.image.channels.size());
    LayerPixel layers(options.layers, out.image, bg);
    RayLayers none;
    none.reset(settings.lights.size());
    layers.begin();
    layers.add(none, Rgb(1.0));
    layers.write(pixel.data(), 1);
    for (std::size_t i = 0; i < out.image.values.size(); ++i) out.image.values[i] = pixel[i % pixel.size()];
    if (options.deep) {
        // No medium: no samples, but the background's where there is one (model.md §9).
        const bool behind = maxComponent(bg) > 0;
        for (int y = 0; y < out.image.height; y += kDeepBandRows) {
            DeepBand band;
            band.x = out.image.x;
            band.y = out.image.y + y;
            band.width = out.image.width;
            band.rows = std::min(kDeepBandRows, out.image.height - y);
            band.counts.assign(std::size_t(band.width) * band.rows, behind ? 1 : 0);
            if (behind)
                band.samples.assign(band.counts.size(), {kEmptyZ, kEmptyZ, 1.0f, float(bg.x), float(bg.y), float(bg.z)});
            options.deep(band);
        }
    }
    return out;
}

Camera resolveCamera(CameraSpec& spec, const FieldSet& fields) {
    // model.md §8: the medium is the union of the density's and the emission's supports.
    bool any = false;
    Vec3 lo, hi;
    for (const DensityField* part : {fields.density, static_cast<const DensityField*>(fields.emission)}) {
        if (!part) continue;
        Vec3 plo, phi;
        part->geometry().worldBounds(plo, phi);
        lo = any ? vmin(lo, plo) : plo;
        hi = any ? vmax(hi, phi) : phi;
        any = true;
    }
    return any ? Camera::resolve(spec, lo, hi) : Camera::resolveEmpty(spec);
}

namespace {

/// model.md §8: the step is in voxels of the smaller of the density's and emission's voxel edges.
double stepVoxelOf(const FieldSet& fields) {
    const double v = fields.density->geometry().voxelSize;
    return fields.emission ? std::min(v, fields.emission->geometry().voxelSize) : v;
}

/// The grid terms of `fields` (null when it has none) and the table they read.
std::unique_ptr<GridTerms> gridTermsOf(const RenderSettings& settings, const FieldSet& fields,
                                       std::unique_ptr<BlackbodyTable>& blackbody) {
    if (!fields.emission && !fields.color) return nullptr;
    auto terms = std::make_unique<GridTerms>();
    const MediumSpec& m = settings.medium;
    terms->emission = fields.emission;
    terms->emissionIsDensity = fields.emission && fields.emission == fields.density;
    terms->temperature = fields.emission ? fields.temperature : nullptr;
    terms->temperatureIsDensity = terms->temperature && terms->temperature == fields.density;
    terms->color = fields.color;
    terms->emissionScale = m.emission_scale;
    terms->emissionColor = m.emission_color;
    terms->temperatureScale = m.temperature_scale;
    terms->temperatureOffset = m.temperature_offset;
    if (terms->temperature) {
        blackbody = std::make_unique<BlackbodyTable>(m.blackbody_mode);
        terms->blackbody = blackbody.get();
    }
    return terms;
}

}  // namespace

namespace {

/// The frame over `density`, a field of a concrete type: the plan, the dense copy if the
/// plan says so, then renderFrame over whichever field the traversal walks.
template <class FieldT>
RenderOutput renderField(RenderSettings& settings, const FieldSet& fields, const FieldT& density,
                         const RenderOptions& options) {
    RenderOutput out;
    const Camera camera = resolveCamera(settings.camera, fields);
    out.worldToCamera = camera.worldToCamera();
    out.worldToNDC = camera.worldToNDC();
    out.image = filmFor(camera, options, settings.lights.size());
    std::unique_ptr<BlackbodyTable> blackbody;
    const std::unique_ptr<GridTerms> terms = gridTermsOf(settings, fields, blackbody);
    const MarchParams params =
        MarchParams::fromSettings(settings, density.geometry(), stepVoxelOf(fields), terms.get());

    const FramePlan plan = planFrame(settings, density, params, camera);
    out.stats.traversal = plan.traversal;
    out.stats.lightCacheNote = plan.lightCacheNote;
    std::vector<BrickOrigin> bricks;
    if (plan.lightCache) workerArena(options.threads).execute([&] { bricks = density.bricks(); });
    const int spp = settings.render.spp;
    if (plan.traversal.dense) {
        const auto setup = std::chrono::steady_clock::now();
        std::unique_ptr<DenseField> dense;
        workerArena(options.threads).execute([&] { dense = densify(density); });
        out.stats.setupSeconds = secondsSince(setup);
        renderFrame(*dense, params, camera, spp, plan, options, bricks, out);
    } else {
        renderFrame(density, params, camera, spp, plan, options, bricks, out);
    }
    return out;
}

}  // namespace

RenderOutput renderImage(RenderSettings& settings, const FieldSet& fields, const RenderOptions& options) {
    if (!fields.density && !fields.emission) return renderEmpty(settings, options);
    if (!fields.density) {
        // Fire without smoke (model.md §8): the medium is the emission's support alone,
        // of no density; the frame marches the emission's spans.
        const std::unique_ptr<SparseField> none = SparseField::withoutDensity(fields.emission->geometry());
        FieldSet fire = fields;
        fire.density = none.get();
        return renderField(settings, fire, *none, options);
    }
    // The one place a field's concrete type is named (a new kind of field: a branch here
    // and its kernels in frame/kernels/).
    if (const auto* sparse = dynamic_cast<const SparseField*>(fields.density))
        return renderField(settings, fields, *sparse, options);
    if (const auto* nano = dynamic_cast<const NanoField*>(fields.density))
        return renderField(settings, fields, *nano, options);
    throw std::logic_error("renderImage: a density field of a type no kernel was compiled for");
}

}  // namespace vdbmarch
