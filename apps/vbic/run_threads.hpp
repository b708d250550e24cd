#pragma once
// `vbic run --threads N`: the process-wide thread pools a run uses, capped before it starts.
namespace vbic::app {

/// Caps the pools every part of the process shares, at `threads` (>= 1) each: OpenCV's
/// parallel_for_ (cv::setNumThreads; 1 runs its functions sequentially), llvmpipe's rasterizer
/// (LP_NUM_THREADS, read when the first renderer is made; 1 rasterizes in the calling thread)
/// and the BLAS / OpenMP pools of the figures' Python (OMP_NUM_THREADS, OPENBLAS_NUM_THREADS,
/// inherited by child processes). Call once at start-up, before any renderer or thread exists.
/// The mission's own threads are capped by scenario::MissionOptions::threads.
void limit_process_threads(int threads);

}  // namespace vbic::app
