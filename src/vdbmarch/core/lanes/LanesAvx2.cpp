// Lanes.h's kernels built for avx2 (CMakeLists.txt sets this file's -m flags).
#define LANES_NAMESPACE avx2
#include "vdbmarch/core/lanes/LaneBodies.h"
