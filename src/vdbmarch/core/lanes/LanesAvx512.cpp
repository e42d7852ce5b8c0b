// Lanes.h's kernels built for avx512 (CMakeLists.txt sets this file's -m flags).
#define LANES_NAMESPACE avx512
#include "vdbmarch/core/lanes/LaneBodies.h"
