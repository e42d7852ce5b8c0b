#include "vdbmarch/pipeline/commands/RenderRun.h"

#include <fmt/format.h>

namespace vdbmarch {

int runRenderCommand(SequenceRequest seq, EventLog& log) {
    const SequenceLog events = log.sequenceLog();
    log.start("render");
    if (isSequence(seq)) {
        const SequenceResult result = runSequence(std::move(seq), events);
        log.summary(&result, result.exitCode(), result.seconds);
        return result.exitCode();
    }
    if (seq.skipExisting) checkRenderRequest(seq.render);  // bad flags fail even when nothing is left to do
    if (seq.skipExisting && outputsComplete(seq.render)) {
        log.info(fmt::format("{} is complete; skipped (--skip-existing)", seq.render.output));
        log.summary(nullptr, 0, 0);
        return 0;
    }
    const RenderSummary done = runRender(std::move(seq.render), events.render);
    log.summary(nullptr, 0, done.seconds);
    return 0;
}

}  // namespace vdbmarch
