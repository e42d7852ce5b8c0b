// The kernels of frames whose steps go to the LayerSink (film/StepSinks.h), over each field type.
#include "vdbmarch/engine/field/dense/DenseField.h"
#include "vdbmarch/engine/field/nanovdb/NanoField.h"
#include "vdbmarch/engine/field/openvdb/SparseField.h"
#include "vdbmarch/engine/frame/KernelDispatch.h"

VDBMARCH_KERNELS(LayerSink, SparseField);
VDBMARCH_KERNELS(LayerSink, DenseField);
VDBMARCH_KERNELS(LayerSink, NanoField);
