#pragma once
/// @file VolumeModule.h
/// The volume side of vdbmarch — the engine, OpenVDB reading and the render and info
/// commands built on them — is a module of its own (vdbmarch_volume.so), opened by the
/// commands that read voxels: loading libopenvdb costs a process some 50 ms of dynamic
/// linking, which `--version`, `--help`, usage errors, `info`, `merge` and `submit` do
/// not pay. The module is not a copy of the rest: it resolves everything else (errors,
/// the log, pending output files, EXR writing, the preview loader) to the executable's
/// own definitions, which the executable exports, so exceptions cross this table and
/// there is one log and one list of files to remove on a signal.
#include <string>
#include <vector>

#include "vdbmarch/pipeline/commands/SequenceCommand.h"
#include "vdbmarch/pipeline/io/openvdb/FileInfo.h"
#include "vdbmarch/pipeline/log/EventLog.h"

namespace vdbmarch {

inline constexpr const char* kVolumeModule = "lib/vdbmarch/vdbmarch_volume.so";

/// Bumped whenever a field below changes meaning, so a stale module is refused.
inline constexpr int kVolumeModuleAbi = 1;

struct VolumeModuleApi {
    int abi = kVolumeModuleAbi;
    /// runRenderCommand (commands/RenderRun.h).
    int (*render)(SequenceRequest request, EventLog& log);
    /// inspectWithOpenVdb (io/openvdb/OpenVdbInspect.h).
    std::vector<GridReport> (*inspect)(const std::string& path);
};

/// @brief The module's table, opened on first use; throws Error(Other) naming the module
/// when it is missing or of another build.
const VolumeModuleApi& volumeModule();

}  // namespace vdbmarch

/// The module's one entry point.
extern "C" const vdbmarch::VolumeModuleApi* vdbmarch_volume_module();
