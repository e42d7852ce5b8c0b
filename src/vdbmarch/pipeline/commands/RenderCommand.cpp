#include "vdbmarch/pipeline/commands/RenderCommand.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <filesystem>
#include <optional>

#include "vdbmarch/pipeline/commands/EngineMessages.h"
#include "vdbmarch/pipeline/commands/LayerFlags.h"
#include "vdbmarch/pipeline/commands/RenderLimits.h"
#include "vdbmarch/core/Error.h"
#include "vdbmarch/core/Lanes.h"
#include "vdbmarch/core/OpticalDepth.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/pipeline/io/DistinctFiles.h"
#include "vdbmarch/pipeline/io/PendingFile.h"
#include "vdbmarch/pipeline/io/exr/DeepExrWriter.h"
#include "vdbmarch/pipeline/io/preview/Preview.h"
#include "vdbmarch/engine/film/Camera.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"
#include "vdbmarch/pipeline/io/openvdb/GridRoles.h"
#include "vdbmarch/pipeline/io/openvdb/VolumeLoader.h"
#include "vdbmarch/engine/field/FieldSet.h"
#include "vdbmarch/engine/frame/Renderer.h"

namespace vdbmarch {

namespace {

std::string mib(double bytes) { return fmt::format("{:.1f} MiB", bytes / (1024.0 * 1024.0)); }

/// Formats and writers before anything slow: a wrong extension is a usage error naming the
/// user's path and the accepted ones, never a failure after the render.
void checkOutputPaths(const RenderRequest& request) {
    if (!hasExrExtension(request.output))
        throw usageError(fmt::format("-o {}: the output must be an OpenEXR file ending in .exr (linear data); "
                                     "use --preview for a display image ({})",
                                     request.output, fmt::join(previewExtensions(), ", ")));
    if (!request.preview.empty()) requirePreviewModule();
    if (!request.preview.empty() && !hasPreviewExtension(request.preview))
        throw usageError(fmt::format("--preview {}: unsupported preview format; accepted extensions: {}",
                                     request.preview, fmt::join(previewExtensions(), ", ")));
    if (request.deep.empty()) return;
    if (!hasExrExtension(request.deep))
        throw usageError(fmt::format("--deep {}: the deep output must be an OpenEXR file ending in .exr", request.deep));
    if (!(request.deepOpacity > 0 && request.deepOpacity <= 1))
        throw usageError(fmt::format("--deep-opacity {:g}: expected a value in (0, 1]", request.deepOpacity));
}

/// The deep EXR's writer over the frame's window, its header the flat one's (less the
/// render time, unknown when the file opens) with the camera resolved ahead of the render.
std::unique_ptr<DeepExrWriter> openDeep(const RenderRequest& request, Scene& scene, const FieldSet& fields,
                                        bool empty, const PendingFile& file) {
    const Camera camera = resolveCamera(scene.camera, fields);
    ExrMetadata meta;
    meta.sceneJson = sceneToJson(scene);
    meta.worldToCamera = camera.worldToCamera();
    meta.worldToNDC = camera.worldToNDC();
    meta.emptyMedium = empty;
    const PixelWindow w = request.options.window.resolve(camera.width(), camera.height());
    return std::make_unique<DeepExrWriter>(file.tempPath(), request.deep, w.x0, w.y0, w.width(), w.height(),
                                           camera.width(), camera.height(), request.exr.compression, meta,
                                           request.deepOpacity);
}

/// The files `request` writes and those it reads, named by their flags.
std::vector<NamedFile> outputFiles(const RenderRequest& request) {
    return {{"-o", request.output}, {"--preview", request.preview}, {"--deep", request.deep},
            {"--log-file", request.logFile}};
}

std::vector<NamedFile> inputFiles(const RenderRequest& request) {
    return {{"the input", request.scene.vdb}, {"--scene", request.sceneFile}};
}

}  // namespace

static std::optional<DisplayConfig> checkRequest(const RenderRequest& request) {
    const Scene& scene = request.scene;
    if (scene.vdb.empty()) throw usageError("no input .vdb: give IN.vdb or a scene file with a \"vdb\" field");
    if (request.output.empty()) throw usageError("no output: give -o OUT.exr");
    validateScene(scene);
    try {
        validateExrCompression(request.exr.compression);
    } catch (const Error& e) {
        throw usageError(std::string("--compression: ") + e.what());
    }
    checkOutputPaths(request);
    requireDistinctFiles(outputFiles(request), inputFiles(request));
    checkFrameLimits(scene, request.exr, !request.preview.empty(), 4 + int(request.options.layers.channels().size()),
                     !request.deep.empty());
    request.options.window.resolve(scene.camera.width, scene.camera.height);  // a crop or tile that fits
    // Fail on unwritable outputs and a broken colour config before a long render.
    checkWritableDirectory(request.output);
    if (!request.deep.empty()) checkWritableDirectory(request.deep);
    const DisplayChoice& d = request.display;
    if (request.preview.empty()) {
        // Named without a preview: still checked, so a typo is not silently ignored.
        if (!d.config.empty() || !d.display.empty() || !d.view.empty()) resolveDisplayConfig(d);
        return std::nullopt;
    }
    checkWritableDirectory(request.preview);
    return resolveDisplayConfig(d);
}

CameraSpec defaultCameraOf(const RenderRequest& request, bool* empty) {
    Scene scene = request.scene;
    validateScene(scene);
    const LoadedVolume volume =
        loadVolume(scene.vdb, scene.grid, scene.render.interpolation, scene.levelset, scene.roleGrids);
    if (empty) *empty = volume.empty();
    resolveCamera(scene.camera, volume.fields());
    return scene.camera;
}

namespace {

/// The grid the scene names, loaded, its warnings logged, and its sizes and sources
/// bounded before the render (RenderLimits.h).
LoadedVolume loadChecked(Scene& scene, const RenderLog& log) {
    LoadedVolume volume =
        loadVolume(scene.vdb, scene.grid, scene.render.interpolation, scene.levelset, scene.roleGrids);
    const LoadReport& report = volume.report;
    for (const auto& w : report.warnings) log.warning(w);
    scene.grid = report.gridLabel;
    if (volume.empty()) return volume;
    const MediumGeometry& geom = *volume.support();
    if (log.verbose) {
        log.verbose(fmt::format("loaded grid '{}' ({}) in {:.3f} s: {} active voxels, {} in memory, voxel size {:g}",
                                report.gridLabel, report.grid.describe(), report.seconds, geom.activeVoxels,
                                mib(double(report.memoryBytes)), geom.voxelSize));
        if (report.negative > 0) log.verbose(fmt::format("{} negative values read as 0", report.negative));
        if (const BrickPool* pool = volume.medium ? volume.medium->brickPool() : nullptr)
            log.verbose(fmt::format("brick pool: {} bricks stored for {} ({}): bricks of one value share one",
                                    pool->storedBricks(), pool->slots(), mib(double(pool->bytes()))));
    }
    checkMediumLimits(scene, geom);
    // model.md §8: with an emission grid of its own the step is the finer voxel's and
    // rays also cross the emission's box: both boxes at the step the march will take.
    if (volume.medium && volume.emission && volume.emission != volume.medium) {
        MediumGeometry d = geom, e = volume.emission->geometry();
        d.voxelSize = e.voxelSize = std::min(geom.voxelSize, e.voxelSize);
        checkMediumLimits(scene, d);
        checkMediumLimits(scene, e);
    }
    // Emission and point lights depend on the grids' values and voxels: bounded here,
    // before the render, not found as an Inf pixel after it.
    SourceExtent extent;
    extent.density = &geom;
    if (volume.emission) {
        extent.emission = &volume.emission->geometry();
        extent.emissionMax = report.emissionMax;
        extent.temperature = volume.temperature != nullptr;
        extent.temperatureMax = report.temperatureMax;
    }
    checkSourceLimits(scene, extent);
    return volume;
}

/// Advice, printed once the frame is written (a refused render prints its one error
/// only): a density scale that would show the medium, and grids rendered in the wrong role.
std::vector<std::string> adviceFor(const Scene& scene, const LoadedVolume& volume) {
    std::vector<std::string> advice;
    if (volume.empty()) return advice;
    const LoadReport& report = volume.report;
    const MediumGeometry& g = *volume.support();
    const double sigmaT = maxComponent(scene.medium.sigma_a + scene.medium.sigma_s);
    const auto depth = opticalDepthAcross(sigmaT, scene.medium.density_scale, report.mean, g.activeVoxels,
                                          g.indexToWorld.determinant());
    if (std::string hint = densityScaleAdvice(scene.medium.density_scale, depth); !hint.empty())
        advice.push_back(std::move(hint));
    // A temperature-only file renders its temperature as density: say so, it is rarely
    // meant (unless the render gives the file's grids their fire roles itself).
    const GridRole role = likelyRole(report.grid);
    const bool firePicked = !scene.roleGrids[GridRole::Emission].empty() || !scene.roleGrids[GridRole::Temperature].empty();
    if (role != GridRole::None && role != GridRole::Density && !firePicked) {
        const std::string& name = report.gridLabel;
        const std::string fire = role == GridRole::Temperature ? fmt::format("--emission-grid {0} --temperature-grid {0}", name)
                                 : role == GridRole::Emission  ? fmt::format("--emission-grid {}", name)
                                                               : "";
        advice.push_back(fmt::format("grid '{}' is named like {} {} grid but was rendered as the density{}", name,
                                     role == GridRole::Emission ? "an" : "a", roleName(role),
                                     fire.empty() ? "" : "; for fire, give it as " + fire));
    } else if (!report.fireFlags.empty()) {
        advice.push_back(fmt::format("grid '{}' rendered as smoke alone; the file has fire or colour grids too: add {} "
                                     "(docs/scene.md, 'Fire')", report.gridLabel, report.fireFlags));
    }
    return advice;
}

/// -v: what the frame chose and how long each part took.
void logStats(const RenderLog& log, const RenderOutput& out, const Scene& scene, bool emptyMedium) {
    const RenderStats& st = out.stats;
    if (emptyMedium)
        log.verbose("traversal: none (the grid is empty: every pixel is the background)");
    else
        log.verbose(fmt::format("traversal: {}; occupancy {:.1f}%, dense copy {} (budget {})", st.traversal.reason,
                                100.0 * st.traversal.occupancy, mib(double(st.traversal.denseBytes)),
                                mib(double(st.traversal.budgetBytes))));
    // The widest the CPU runs unless VDBMARCH_SIMD names a narrower one; the same pixels at each.
    log.verbose(fmt::format("simd: {} (camera steps {} at a time, frames without grid terms, layers or deep)",
                            lanes::levelName(lanes::kernels().level), lanes::kLanes));
    if (st.traversal.dense) log.verbose(fmt::format("dense copy built in {:.3f} s", st.setupSeconds));
    if (!st.lightCacheNote.empty()) log.verbose(st.lightCacheNote);
    if (st.lightCache.bricks > 0) {
        const auto& c = st.lightCache;
        log.verbose(fmt::format("light cache ({}) built in {:.3f} s{}: {} bricks x lights at 8/4/2/1 voxels "
                                "{}/{}/{}/{} ({} with the near field), {} left to exact shadow rays; {} shadow rays",
                                mib(double(c.bytes)), st.lightCacheSeconds,
                                st.footprintSeconds > 0 ? fmt::format(" ({:.3f} s of it the camera pre-pass)", st.footprintSeconds) : "",
                                c.bricks, c.perLevel[0], c.perLevel[1], c.perLevel[2], c.perLevel[3], c.nearField,
                                c.perLevel[4], c.shadowRays));
    }
    const double s = std::max(st.renderSeconds, 1e-9);
    log.verbose(fmt::format("rendered {}x{} spp {} in {:.3f} s: {:.3g} rays/s, {:.3g} samples/s "
                            "({} camera + {} shadow samples)",
                            out.image.width, out.image.height, scene.render.spp, st.renderSeconds,
                            double(st.cameraRays) / s, double(st.samples + st.shadowSamples) / s, st.samples,
                            st.shadowSamples));
}

/// The EXR, the preview and the deep file (already streamed), committed together: all or none.
void writeOutputs(const RenderRequest& request, const RenderOutput& out, const ExrMetadata& meta,
                  const std::optional<DisplayConfig>& display, std::optional<PendingFile>& deepFile,
                  const DeepExrWriter* deep, const RenderLog& log) {
    PendingFile exr(request.output);
    writeExr(exr.tempPath(), out.image, request.exr, meta, request.output);
    std::optional<PendingFile> preview;
    std::vector<PendingFile*> outputs = {&exr};
    if (display) {
        preview.emplace(request.preview);
        writePreview(preview->tempPath(), out.image, *display, request.preview);
        outputs.push_back(&*preview);
    }
    if (deepFile) outputs.push_back(&*deepFile);
    commitTogether(outputs);
    if (!log.verbose) return;
    log.verbose(fmt::format("wrote {}{}{}", request.output, preview ? ", " + request.preview : "",
                            deep ? ", " + request.deep : ""));
    if (deep) {
        std::error_code ec;
        const auto bytes = std::filesystem::file_size(request.deep, ec);
        log.verbose(fmt::format("deep: {} samples, {:.2f} a pixel (deep opacity {:g}), {}", deep->samples(),
                                double(deep->samples()) / std::max<double>(1.0, double(out.image.width) * out.image.height),
                                request.deepOpacity, ec ? std::string("size unknown") : mib(double(bytes))));
    }
}

/// The whole command: check, load, render, write, advise.
RenderSummary renderRequest(RenderRequest request, const RenderLog& log) {
    const auto start = std::chrono::steady_clock::now();
    Scene& scene = request.scene;
    const std::optional<DisplayConfig> display = checkRequest(request);
    const int requestedThreads = request.options.threads;
    request.options.threads = effectiveThreads(requestedThreads);
    if (log.verbose && request.options.threads != requestedThreads && requestedThreads > 0)
        log.verbose(fmt::format("--threads {} capped to the machine's {}", requestedThreads, request.options.threads));
    std::error_code ec;
    const auto absolute = std::filesystem::absolute(scene.vdb, ec);
    if (!ec) scene.vdb = absolute.lexically_normal().string();

    const LoadedVolume volume = loadChecked(scene, log);
    const std::vector<std::string> advice = adviceFor(scene, volume);
    // The deep file streams during the render: opened first, committed with the others.
    std::optional<PendingFile> deepFile;
    std::unique_ptr<DeepExrWriter> deep;
    if (!request.deep.empty()) {
        deepFile.emplace(request.deep);
        deep = openDeep(request, scene, volume.fields(), volume.empty(), *deepFile);
        request.options.deep = [&deep](const DeepBand& band) { deep->write(band); };
        request.options.deepOpacity = request.deepOpacity;
    }
    RenderOutput out = renderImage(scene, volume.fields(), request.options);
    if (deep) deep->finish();
    checkPixels(out.image, request.exr);
    if (log.verbose) logStats(log, out, scene, volume.empty());

    ExrMetadata meta;
    meta.sceneJson = sceneToJson(scene);
    meta.worldToCamera = out.worldToCamera;
    meta.worldToNDC = out.worldToNDC;
    meta.renderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    meta.emptyMedium = volume.empty();
    meta.layers = layerMeanings(request.options.layers, scene);
    writeOutputs(request, out, meta, display, deepFile, deep.get(), log);
    for (const std::string& a : advice) log.warning(a);
    RenderSummary summary;
    summary.scene = std::move(scene);
    summary.stats = out.stats;
    summary.emptyMedium = volume.empty();
    summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

}  // namespace

std::optional<DisplayConfig> checkRenderRequest(const RenderRequest& request) {
    return inUserTerms(request.scene, [&] { return checkRequest(request); });
}

RenderSummary runRender(RenderRequest request, const RenderLog& log) {
    const Scene scene = request.scene;  // the words of an engine error: the file and grid asked for
    return inUserTerms(scene, [&] { return renderRequest(std::move(request), log); });
}

}  // namespace vdbmarch
