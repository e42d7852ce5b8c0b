// The kernels of frames whose steps go to the LayerDeepSink (film/StepSinks.h), over each field type.
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/nanovdb/NanoField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/KernelDispatch.h"

VDBMARCH_KERNELS(LayerDeepSink, SparseField);
VDBMARCH_KERNELS(LayerDeepSink, DenseField);
VDBMARCH_KERNELS(LayerDeepSink, NanoField);
