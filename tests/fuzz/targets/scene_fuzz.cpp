/// @file scene_fuzz.cpp
/// libFuzzer target for the scene file parser (scene/SceneJson.h, sceneFromJson): every
/// input must parse or end as one Usage error whose message is one line; anything else
/// (another exception, a crash, a sanitizer report, a stack overflow) is a finding.
/// Build and run: scripts/fuzz.sh.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "vdbmarch/core/Error.h"
#include "vdbmarch/pipeline/scene/SceneJson.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size > vdbmarch::kMaxSceneFileBytes) return 0;  // loadSceneFile refuses larger files
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const vdbmarch::Scene s = vdbmarch::sceneFromJson(text, "/fuzz", "fuzz.json");
        // A parsed scene must survive its own round trip.
        (void)vdbmarch::sceneFromJson(vdbmarch::sceneToJson(s), "/fuzz", "roundtrip.json");
    } catch (const vdbmarch::Error& e) {
        if (e.kind() != vdbmarch::ErrorKind::Usage) std::abort();
        const std::string m = vdbmarch::singleLine(e.what(), 4000);
        if (m.empty()) std::abort();
    }
    return 0;
}
