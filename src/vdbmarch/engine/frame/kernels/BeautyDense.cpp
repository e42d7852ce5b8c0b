// The kernels of frames whose steps go to the NoSink (film/StepSinks.h), over a DenseField:
// the most forms of any sink (grey σt among them), so a file of their own per field.
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/frame/KernelDispatch.h"

VDBMARCH_KERNELS(NoSink, DenseField);
