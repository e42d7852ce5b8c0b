#pragma once
/// @file WorkerArena.h
/// The TBB arena every parallel stage of a frame runs in: `threads` workers (RenderOptions::
/// threads), 0 for all cores. Pixels never depend on it; only the work's speed does.
#include <tbb/task_arena.h>

namespace vdbmarch {

inline tbb::task_arena workerArena(int threads) {
    return tbb::task_arena(threads > 0 ? threads : tbb::task_arena::automatic);
}

}  // namespace vdbmarch
