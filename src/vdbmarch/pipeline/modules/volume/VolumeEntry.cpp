// The volume module's entry point (modules/VolumeModule.h): its table.
#include "vdbmarch/pipeline/commands/RenderRun.h"
#include "vdbmarch/pipeline/io/openvdb/OpenVdbInspect.h"
#include "vdbmarch/pipeline/modules/VolumeModule.h"

extern "C" __attribute__((visibility("default"))) const vdbmarch::VolumeModuleApi* vdbmarch_volume_module() {
    static const vdbmarch::VolumeModuleApi table{vdbmarch::kVolumeModuleAbi, &vdbmarch::runRenderCommand,
                                                 &vdbmarch::inspectWithOpenVdb};
    return &table;
}
