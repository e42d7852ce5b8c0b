// The kernels of frames whose steps go to the LayerSink (film/StepSinks.h).
#include "vdbmarch/engine/frame/KernelDispatch.h"

VDBMARCH_KERNELS_OF(LayerSink);
