// Lanes.h's kernels built for the x86-64 baseline (SSE2).
#define LANES_NAMESPACE baseline
#include "vdbmarch/core/lanes/LaneBodies.h"
