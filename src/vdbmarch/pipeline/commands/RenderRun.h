#pragma once
/// @file RenderRun.h
/// `vdbmarch render` once its flags are read: the sequence or the still the request
/// names, --skip-existing, and the run's start and summary events in the log.
#include "vdbmarch/pipeline/commands/SequenceCommand.h"
#include "vdbmarch/pipeline/log/EventLog.h"

namespace vdbmarch {

/// @brief Renders `request`; returns the exit code (a sequence's first failed frame's),
/// throws Error when the request fails as a whole.
int runRenderCommand(SequenceRequest request, EventLog& log);

}  // namespace vdbmarch
