// The kernels of frames whose steps go to the LayerDeepSink (film/StepSinks.h).
#include "vdbmarch/engine/frame/KernelDispatch.h"

VDBMARCH_KERNELS_OF(LayerDeepSink);
