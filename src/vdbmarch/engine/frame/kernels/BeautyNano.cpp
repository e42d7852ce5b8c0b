// The kernels of frames whose steps go to the NoSink (film/StepSinks.h), over a NanoField:
// the most forms of any sink (grey σt among them), so a file of their own per field.
#include "vdbmarch/engine/field/nanovdb/NanoField.h"
#include "vdbmarch/engine/frame/KernelDispatch.h"

VDBMARCH_KERNELS(NoSink, NanoField);
