// The front end, the mapper and the keyframes' dense points of one scan, optionally in a worker
// thread that processes the queued frames in order.
#include "vbic/perception/mapping_session.hpp"

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

namespace vbic::perception {

void MappingSessionParams::validate() const {
  if (camera != CameraKind::stereo && camera != CameraKind::rgbd) {
    throw std::invalid_argument("MappingSessionParams: camera must be stereo or rgbd");
  }
  if (max_frames_in_flight < 0 || max_frames_in_flight > 64) {
    throw std::invalid_argument("MappingSessionParams: max_frames_in_flight must be in [0, 64], got " +
                                std::to_string(max_frames_in_flight));
  }
  front_end.validate();
  mapper.validate();
  dense_cloud.validate();
}

struct MappingSession::Impl {
  Impl(const StereoCalibration& c, const MappingSessionParams& p) : calib(c), params(p), mapper(c, p.mapper) {}

  struct Outcome {
    SessionFrameResult result;
    std::exception_ptr error;
  };

  // Everything one frame costs: features, tracking, and a keyframe's dense points.
  Outcome process(const CameraImages& images, int index) {
    using Clock = std::chrono::steady_clock;
    const auto ms_since = [](Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); };
    Outcome out;
    try {
      const auto t0 = Clock::now();
      const Frame frame = params.camera == CameraKind::stereo
                              ? make_stereo_frame(images.colour, images.right, calib, params.front_end, images.timestamp_s)
                              : make_rgbd_frame(images.colour, images.depth, calib, params.front_end, images.timestamp_s);
      out.result.front_end_ms = ms_since(t0);
      out.result.track = mapper.track(frame);
      if (out.result.track.keyframe && params.dense && !finished) {
        const auto t1 = Clock::now();
        keyframe_points_C.emplace(index, points_C(images));
        out.result.dense_ms = ms_since(t1);
      }
    } catch (...) {
      out.error = std::current_exception();
    }
    return out;
  }

  [[nodiscard]] std::vector<Eigen::Vector3d> points_C(const CameraImages& images) const {
    return params.camera == CameraKind::stereo ? stereo_points_C(images.colour, images.right, calib, params.dense_cloud)
                                               : depth_points_C(images.depth, calib, params.dense_cloud);
  }

  void work() {
    for (;;) {
      std::pair<int, CameraImages> job;
      {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait(lock, [&] { return stopping || !queue.empty(); });
        if (queue.empty()) return;  // stopping, nothing left
        job = std::move(queue.front());
        queue.pop_front();
      }
      Outcome out = process(job.second, job.first);
      {
        std::lock_guard<std::mutex> lock(mutex);
        done.push_back(std::move(out));
        ++processed;
      }
      changed.notify_all();
    }
  }

  void require_idle(const char* call) const {
    if (taken != added) {
      throw std::logic_error(std::string("MappingSession::") + call + ": " + std::to_string(added - taken) +
                             " frame result(s) not taken yet");
    }
  }

  const StereoCalibration calib;
  const MappingSessionParams params;
  FeatureMapper mapper;  // used by the worker while frames are in flight, else by the caller
  std::map<int, std::vector<Eigen::Vector3d>> keyframe_points_C;  // by frame index, until finish()
  bool finished = false;

  int added = 0, taken = 0;  // the caller's counts
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<std::pair<int, CameraImages>> queue;  // waiting for the worker
  std::deque<Outcome> done;                        // results not taken yet, in frame order
  int processed = 0;
  bool stopping = false;
  std::thread worker;
};

MappingSession::MappingSession(const StereoCalibration& calib, const MappingSessionParams& params) {
  params.validate();
  calib.validate();
  impl_ = std::make_unique<Impl>(calib, params);
  if (params.max_frames_in_flight > 0) impl_->worker = std::thread([this] { impl_->work(); });
}

MappingSession::~MappingSession() {
  if (impl_ && impl_->worker.joinable()) {
    {
      std::lock_guard<std::mutex> lock(impl_->mutex);
      impl_->stopping = true;
    }
    impl_->changed.notify_all();
    impl_->worker.join();
  }
}

namespace {

void check_image_size(int width, int height, const geometry::PinholeIntrinsics& K, const char* which) {
  if (width != K.width || height != K.height) {
    throw std::invalid_argument(std::string("MappingSession::add_frame: the ") + which + " image is " +
                                std::to_string(width) + "x" + std::to_string(height) + ", the calibration's " +
                                std::to_string(K.width) + "x" + std::to_string(K.height));
  }
}

}  // namespace

int MappingSession::add_frame(CameraImages images) {
  Impl& m = *impl_;
  const geometry::PinholeIntrinsics& K = m.calib.intrinsics;
  check_image_size(images.colour.width, images.colour.height, K, "colour (left)");
  if (m.params.camera == CameraKind::stereo) {
    check_image_size(images.right.width, images.right.height, K, "right");
  } else {
    check_image_size(images.depth.width, images.depth.height, K, "depth");
  }
  const int index = m.added++;
  if (!m.worker.joinable()) {
    m.done.push_back(m.process(images, index));
    return index;
  }
  {
    std::unique_lock<std::mutex> lock(m.mutex);
    m.changed.wait(lock, [&] { return index - m.processed < m.params.max_frames_in_flight; });
    m.queue.emplace_back(index, std::move(images));
  }
  m.changed.notify_all();
  return index;
}

SessionFrameResult MappingSession::take_result() {
  Impl& m = *impl_;
  if (m.taken == m.added) throw std::logic_error("MappingSession::take_result: every frame's result was taken");
  Impl::Outcome out;
  {
    std::unique_lock<std::mutex> lock(m.mutex);
    m.changed.wait(lock, [&] { return !m.done.empty(); });
    out = std::move(m.done.front());
    m.done.pop_front();
  }
  ++m.taken;
  if (out.error) std::rethrow_exception(out.error);
  return out.result;
}

int MappingSession::frames_added() const { return impl_->added; }
int MappingSession::results_taken() const { return impl_->taken; }

MapperSummary MappingSession::finish() {
  impl_->require_idle("finish");
  impl_->finished = true;
  return impl_->mapper.finish();
}

std::vector<TrajectoryPose> MappingSession::trajectory() const {
  impl_->require_idle("trajectory");
  return impl_->mapper.trajectory();
}

std::vector<KeyframePose> MappingSession::keyframes() const {
  impl_->require_idle("keyframes");
  return impl_->mapper.keyframes();
}

std::vector<MappedPoint> MappingSession::map_points(int min_observations) const {
  impl_->require_idle("map_points");
  return impl_->mapper.map_points(min_observations);
}

geometry::PointCloud MappingSession::dense_cloud_M() const {
  impl_->require_idle("dense_cloud_M");
  if (!impl_->params.dense) return {};
  DenseCloudParams params = impl_->params.dense_cloud;
  const std::vector<KeyframePose> keyframes = impl_->mapper.keyframes();
  if (keyframes.size() < 2) params.min_views = 1;
  DenseCloudBuilder builder(params);
  for (const KeyframePose& kf : keyframes) {
    const auto it = impl_->keyframe_points_C.find(kf.frame_index);
    if (it != impl_->keyframe_points_C.end()) builder.add(it->second, kf.X_MC);
  }
  return builder.build();
}

std::vector<Eigen::Vector3d> MappingSession::dense_points_C(const CameraImages& images) const {
  return impl_->points_C(images);
}

}  // namespace vbic::perception
