// The kernels of frames whose steps go to the DeepSink (film/StepSinks.h), over each field type.
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/nanovdb/NanoField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/KernelDispatch.h"

VDBMARCH_KERNELS(DeepSink, SparseField);
VDBMARCH_KERNELS(DeepSink, DenseField);
VDBMARCH_KERNELS(DeepSink, NanoField);
