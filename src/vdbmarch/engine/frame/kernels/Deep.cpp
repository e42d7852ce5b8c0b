// The kernels of frames whose steps go to the DeepSink (film/StepSinks.h).
#include "vdbmarch/engine/frame/KernelDispatch.h"

VDBMARCH_KERNELS_OF(DeepSink);
