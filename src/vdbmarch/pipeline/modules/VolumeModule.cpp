#include "vdbmarch/pipeline/modules/VolumeModule.h"

#include "vdbmarch/pipeline/modules/ModuleLoader.h"

namespace vdbmarch {

const VolumeModuleApi& volumeModule() {
    return *static_cast<const VolumeModuleApi*>(
        openModuleTable(kVolumeModule, "vdbmarch_volume_module", "volume module", kVolumeModuleAbi));
}

}  // namespace vdbmarch
