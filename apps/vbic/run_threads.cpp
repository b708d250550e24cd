// `vbic run --threads N`: see run_threads.hpp.
#include "run_threads.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <thread>

namespace vbic::app {

void limit_process_threads(int threads) {
  // Never more than the defaults (as many as CPUs): a cap, not a request.
  const int cpus = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int n = std::clamp(threads, 1, cpus);
  cv::setNumThreads(n);
  // llvmpipe: 0 is "no worker threads, rasterize in the calling thread".
  ::setenv("LP_NUM_THREADS", std::to_string(n == 1 ? 0 : n).c_str(), 1);
  ::setenv("OMP_NUM_THREADS", std::to_string(n).c_str(), 1);
  ::setenv("OPENBLAS_NUM_THREADS", std::to_string(n).c_str(), 1);
}

}  // namespace vbic::app
