// Dense clouds of rendered views of the bundled targets, against their true meshes.
#include "vbic/perception/dense_cloud.hpp"

#include "perception/scan_fixture.hpp"
#include "vbic/perception/front_end.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <chrono>
#include <cstdio>
#include <set>

namespace vbic::perception {
namespace {

struct CloudError {
  std::size_t points = 0;
  double median_m = std::numeric_limits<double>::quiet_NaN();
  double within_1cm = 0.0;
};

CloudError cloud_error_W(const std::vector<Eigen::Vector3d>& points_W, const std::vector<io::TriangleMesh>& meshes_W) {
  std::vector<testing::MeshDistance> distances;
  for (const auto& mesh : meshes_W) distances.emplace_back(mesh);
  std::vector<double> errors;
  for (const Eigen::Vector3d& p : points_W) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& md : distances) d = std::min(d, md.distance(p));
    errors.push_back(d);
  }
  CloudError e;
  e.points = errors.size();
  if (errors.empty()) return e;
  std::sort(errors.begin(), errors.end());
  e.median_m = errors[errors.size() / 2];
  e.within_1cm = static_cast<double>(std::upper_bound(errors.begin(), errors.end(), 0.01) - errors.begin()) /
                 static_cast<double>(errors.size());
  return e;
}

std::vector<Eigen::Vector3d> transformed(const geometry::Posed& X_AB, const std::vector<Eigen::Vector3d>& p_B) {
  std::vector<Eigen::Vector3d> p_A;
  for (const auto& p : p_B) p_A.push_back(X_AB * p);
  return p_A;
}

// The board (1.0 × 0.8 m, face z_T = 0) seen head-on by the rig's left camera at `distance_m`.
struct BoardView {
  testing::SceneData scene = testing::load_scene("board");
  geometry::Posed X_WT = io::load_scene_file("data/scenes/board.yaml").targets.at(0).X_WT;
  render::CameraRigParams rig_params;
  StereoCalibration calib{rig_params.intrinsics, rig_params.baseline_m};
  geometry::Posed X_WC_at(double distance_m) const {
    return geometry::look_at_camera_pose(X_WT * Eigen::Vector3d(0, 0, distance_m), X_WT.translation());
  }
};

// Share of the 1 cm cells of the board, whose centres both cameras see, that hold a point.
double board_coverage(const BoardView& b, const geometry::Posed& X_WC, const std::vector<Eigen::Vector3d>& points_W) {
  const geometry::PinholeIntrinsics& K = b.calib.intrinsics;
  const geometry::Posed X_WR = X_WC * Eigen::Translation3d(b.calib.baseline_m, 0, 0);
  const auto sees = [&](const geometry::Posed& X_WCam, const Eigen::Vector3d& p_W) {
    const Eigen::Vector3d p_C = X_WCam.inverse() * p_W;
    const Eigen::Vector2d uv = K.project(p_C);
    return p_C.z() > 0 && K.contains(uv.x(), uv.y());
  };
  std::set<std::pair<int, int>> hit;
  for (const auto& p_W : points_W) {
    const Eigen::Vector3d p_T = b.X_WT.inverse() * p_W;
    hit.emplace(static_cast<int>(std::floor(p_T.x() / 0.01)), static_cast<int>(std::floor(p_T.y() / 0.01)));
  }
  int visible = 0, covered = 0;
  for (int i = -50; i < 50; ++i) {
    for (int j = -40; j < 40; ++j) {
      const Eigen::Vector3d c_W = b.X_WT * Eigen::Vector3d((i + 0.5) * 0.01, (j + 0.5) * 0.01, 0.0);
      if (!sees(X_WC, c_W) || !sees(X_WR, c_W)) continue;
      ++visible;
      covered += hit.count({i, j}) ? 1 : 0;
    }
  }
  return visible > 0 ? static_cast<double>(covered) / visible : 0.0;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(DenseCloud, DisparityRangeFromCalibration) {
  const render::CameraRigParams rig;
  const StereoCalibration calib{rig.intrinsics, rig.baseline_m};
  const DisparityRange range = DenseCloudParams{}.disparity_range(calib);
  // f b ≈ 23 px: 2.5 m is 9.2 px, 0.3 m is 77 px.
  EXPECT_EQ(range.min_px, 9);
  EXPECT_EQ(range.count, 80);
  DenseCloudParams wide;
  wide.num_disparities = 128;
  EXPECT_EQ(wide.disparity_range(calib).count, 128);
}

TEST(DenseCloud, StereoBoardHeadOn) {
  BoardView b;
  render::CameraRig rig(*b.scene.renderer, b.rig_params);
  const geometry::Posed X_WC = b.X_WC_at(1.0);
  const render::StereoFrame images = rig.render_stereo(X_WC);
  // refine 0 is SGBM's own sub-pixel disparity, for the comparison in docs/mapping.md.
  for (const int refine : {0, 3}) {
    DenseCloudParams params;
    params.refine_half_size_px = refine;
    const auto start = std::chrono::steady_clock::now();
    const std::vector<Eigen::Vector3d> points_C = stereo_points_C(images.left, images.right, b.calib, params);
    const double seconds = seconds_since(start);
    const std::vector<Eigen::Vector3d> points_W = transformed(X_WC, points_C);
    const CloudError e = cloud_error_W(points_W, b.scene.meshes);
    const double coverage = board_coverage(b, X_WC, points_W);
    std::printf("[ info     ] board head-on 1 m, refine %d: %zu pts, median %.2f mm, %.1f %% < 1 cm, "
                "coverage %.1f %% of 1 cm cells, %.0f ms\n",
                refine, e.points, 1e3 * e.median_m, 100.0 * e.within_1cm, 100.0 * coverage, 1e3 * seconds);
    if (refine > 0) {
      EXPECT_LE(e.median_m, 0.0025);
      EXPECT_GE(e.within_1cm, 0.95);
      EXPECT_GE(coverage, 0.90);
    }
  }
  // For comparison: the stereo ORB features of the same pair, as the sparse map starts from.
  const Frame frame = make_stereo_frame(images.left, images.right, b.calib);
  std::vector<Eigen::Vector3d> sparse_W;
  for (const Feature& f : frame.features) {
    if (f.depth_m > 0) sparse_W.push_back(X_WC * b.calib.intrinsics.unproject(f.uv.x(), f.uv.y(), f.depth_m));
  }
  std::printf("[ info     ] board head-on 1 m, ORB stereo features: %zu pts, coverage %.1f %%\n", sparse_W.size(),
              100.0 * board_coverage(b, X_WC, sparse_W));
}

TEST(DenseCloud, StereoHalfCylinderOblique) {
  // 25° round the axis from the crest at 1 m: the surface recedes at up to ~60° across the image.
  testing::SceneData scene = testing::load_scene("half_cylinder");
  render::CameraRigParams rig_params;
  render::CameraRig rig(*scene.renderer, rig_params);
  const StereoCalibration calib{rig_params.intrinsics, rig_params.baseline_m};
  const geometry::Posed X_WC = testing::arc_poses({1.5, 0.0, 1.5}, {-1.0, 0.0, 0.0}, 1.0, 50.0, 2).back();
  const render::StereoFrame images = rig.render_stereo(X_WC);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Vector3d> points_C = stereo_points_C(images.left, images.right, calib);
  const double seconds = seconds_since(start);
  const CloudError e = cloud_error_W(transformed(X_WC, points_C), scene.meshes);
  std::printf("[ info     ] half_cylinder 25 deg off the crest, 1 m: %zu pts, median %.2f mm, %.1f %% < 1 cm, %.0f ms\n",
              e.points, 1e3 * e.median_m, 100.0 * e.within_1cm, 1e3 * seconds);
  EXPECT_GT(e.points, 10000u);
  EXPECT_LE(e.median_m, 0.003);
  EXPECT_GE(e.within_1cm, 0.95);
}

TEST(DenseCloud, DepthFreeform) {
  testing::SceneData scene = testing::load_scene("freeform");
  render::CameraRigParams rig_params;  // depth noise σ_z = 1 mm + 1 mm·z² (2 mm at 1 m)
  render::CameraRig rig(*scene.renderer, rig_params);
  const StereoCalibration calib{rig_params.intrinsics, 0.08};
  const geometry::Posed X_WC = testing::arc_poses({1.6, 0.0, 1.5}, {-1.0, 0.0, 0.0}, 1.0, 30.0, 2).front();
  const render::RgbdFrame images = rig.render_rgbd(X_WC);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<Eigen::Vector3d> points_C = depth_points_C(images.depth, calib);
  const double seconds = seconds_since(start);
  const CloudError e = cloud_error_W(transformed(X_WC, points_C), scene.meshes);
  std::printf("[ info     ] freeform RGB-D 1 m: %zu pts, median %.2f mm, %.1f %% < 1 cm, %.1f ms\n", e.points,
              1e3 * e.median_m, 100.0 * e.within_1cm, 1e3 * seconds);
  EXPECT_GT(e.points, 20000u);
  EXPECT_LE(e.median_m, 0.002);  // 0.67 σ of the depth noise, less where the surface is oblique
  EXPECT_GE(e.within_1cm, 0.99);
}

TEST(DenseCloud, FusedStereoViewsAtKnownPoses) {
  BoardView b;
  render::CameraRig rig(*b.scene.renderer, b.rig_params);
  const Eigen::Vector3d normal_W = b.X_WT.linear().col(2);
  const std::vector<geometry::Posed> poses = testing::arc_poses(b.X_WT.translation(), normal_W, 1.0, 30.0, 3);
  const geometry::Posed X_WM = poses.front();
  std::vector<std::vector<Eigen::Vector3d>> views;
  double worst_single_median = 0.0;
  for (const geometry::Posed& X_WC : poses) {
    const render::StereoFrame images = rig.render_stereo(X_WC);
    views.push_back(stereo_points_C(images.left, images.right, b.calib));
    const CloudError e = cloud_error_W(transformed(X_WC, views.back()), b.scene.meshes);
    worst_single_median = std::max(worst_single_median, e.median_m);
  }
  for (const int min_views : {1, 2}) {
    DenseCloudParams params;
    params.min_views = min_views;
    DenseCloudBuilder builder(params);
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < poses.size(); ++i) builder.add(views[i], X_WM.inverse() * poses[i]);
    const geometry::PointCloud cloud_M = builder.build();
    const double seconds = seconds_since(start);
    const std::vector<Eigen::Vector3d> points_W = transformed(X_WM, cloud_M.points);
    const CloudError e = cloud_error_W(points_W, b.scene.meshes);
    const double coverage = board_coverage(b, poses[1], points_W);
    std::printf("[ info     ] board, 3 views fused, min_views %d: %zu voxels of %zu, median %.2f mm (single views "
                "<= %.2f), %.2f %% < 1 cm, coverage %.1f %%, %.0f ms\n",
                min_views, e.points, builder.occupied_voxels(), 1e3 * e.median_m, 1e3 * worst_single_median,
                100.0 * e.within_1cm, 100.0 * coverage, 1e3 * seconds);
    EXPECT_EQ(builder.views(), 3);
    EXPECT_GE(coverage, 0.90);
    EXPECT_LE(e.median_m, worst_single_median);
    EXPECT_GE(e.within_1cm, 0.95);
  }
}

// The mission's flow: the mapper's keyframes, their images, the mapper's poses (never the truth).
TEST(DenseCloud, FusedAtMapperKeyframes) {
  BoardView b;
  render::CameraRig rig(*b.scene.renderer, b.rig_params);
  const Eigen::Vector3d normal_W = b.X_WT.linear().col(2);
  const std::vector<geometry::Posed> poses = testing::arc_poses(b.X_WT.translation(), normal_W, 1.0, 30.0, 12);
  FeatureMapper mapper(b.calib);
  std::vector<render::StereoFrame> images;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    images.push_back(rig.render_stereo(poses[i]));
    (void)mapper.track(make_stereo_frame(images.back().left, images.back().right, b.calib, {}, 0.1 * i));
  }
  ASSERT_TRUE(mapper.finish().ok);
  DenseCloudBuilder builder;
  double dense_seconds = 0.0;
  for (const KeyframePose& kf : mapper.keyframes()) {
    const render::StereoFrame& frame = images.at(static_cast<std::size_t>(kf.frame_index));
    const auto start = std::chrono::steady_clock::now();
    builder.add(stereo_points_C(frame.left, frame.right, b.calib), kf.X_MC);
    dense_seconds += seconds_since(start);
  }
  const auto start = std::chrono::steady_clock::now();
  const geometry::PointCloud cloud_M = builder.build();
  const double build_seconds = seconds_since(start);
  const geometry::Posed X_WM = poses.front();  // M is the first camera's frame
  const std::vector<Eigen::Vector3d> points_W = transformed(X_WM, cloud_M.points);
  const CloudError e = cloud_error_W(points_W, b.scene.meshes);
  const double coverage = board_coverage(b, poses[poses.size() / 2], points_W);
  std::vector<Eigen::Vector3d> sparse_W;
  for (const MappedPoint& p : mapper.map_points()) sparse_W.push_back(X_WM * p.p_M);
  const CloudError sparse = cloud_error_W(sparse_W, b.scene.meshes);
  std::printf("[ info     ] board, %d mapper keyframes fused: %zu pts, median %.2f mm, %.2f %% < 1 cm, coverage "
              "%.1f %% (sparse map: %zu pts, median %.2f mm, coverage %.1f %%); %.0f ms/keyframe, build %.0f ms\n",
              builder.views(), e.points, 1e3 * e.median_m, 100.0 * e.within_1cm,
              100.0 * coverage, sparse.points, 1e3 * sparse.median_m,
              100.0 * board_coverage(b, poses[poses.size() / 2], sparse_W),
              1e3 * dense_seconds / builder.views(), 1e3 * build_seconds);
  EXPECT_GE(builder.views(), 2);
  EXPECT_LE(e.median_m, 0.003);
  EXPECT_GE(e.within_1cm, 0.95);
  EXPECT_GE(coverage, 0.90);
}

TEST(DenseCloudBuilder, AveragesPerVoxelAndCountsViews) {
  DenseCloudParams params;
  params.voxel_m = 0.01;
  params.min_views = 2;
  DenseCloudBuilder builder(params);
  const geometry::Posed I = geometry::Posed::Identity();
  // Voxel (0, 0, 0) twice from view 0, once from view 1; voxel (10, 0, 0) by view 0 only.
  builder.add({{0.002, 0.002, 0.002}, {0.004, 0.004, 0.004}, {0.105, 0.005, 0.005}}, I);
  geometry::Posed shifted = I;
  shifted.translation() = Eigen::Vector3d(0.001, 0.001, 0.001);
  builder.add({{0.005, 0.005, 0.005}}, shifted);  // lands at (0.006, 0.006, 0.006)
  // A neighbour of (10, 0, 0) seen by view 1: with it, voxel 10 has support from two views.
  const geometry::PointCloud two = builder.build();
  ASSERT_EQ(two.size(), 1u);
  EXPECT_TRUE(two.points[0].isApprox(Eigen::Vector3d::Constant(0.004), 1e-12));
  builder.add({{0.115, 0.005, 0.005}}, I);
  EXPECT_EQ(builder.build().size(), 3u);
  EXPECT_EQ(builder.views(), 3);
  EXPECT_EQ(builder.occupied_voxels(), 3u);

  params.min_views = 1;
  DenseCloudBuilder all(params);
  all.add({{0.5, 0.0, 0.0}, {-0.5, 0.0, 0.0}, {0.0, 0.3, 0.0}}, I);
  const geometry::PointCloud cloud = all.build();
  ASSERT_EQ(cloud.size(), 3u);
  // Sorted by voxel index (x first), whatever the insertion order.
  EXPECT_LT(cloud.points[0].x(), cloud.points[1].x());
  EXPECT_LT(cloud.points[1].x(), cloud.points[2].x());
}

TEST(DenseCloudBuilder, RejectsBadInput) {
  DenseCloudBuilder builder;
  geometry::Posed bad = geometry::Posed::Identity();
  bad.linear() *= 2.0;
  EXPECT_THROW(builder.add({{0, 0, 1}}, bad), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(builder.add({{0, 0, 1}, {0, nan, 1}}, geometry::Posed::Identity()), std::invalid_argument);
  EXPECT_THROW(builder.add({{0, 0, 1e5}}, geometry::Posed::Identity()), std::invalid_argument);
  EXPECT_EQ(builder.views(), 0);  // nothing was added
  EXPECT_EQ(builder.occupied_voxels(), 0u);
  DenseCloudParams params;
  params.voxel_m = 0.0;
  EXPECT_THROW(DenseCloudBuilder{params}, std::invalid_argument);
}

TEST(DenseCloud, RejectsBadInput) {
  const StereoCalibration calib{geometry::PinholeIntrinsics::from_horizontal_fov(64, 48, 1.2), 0.05};
  io::RgbImage image{64, 48, std::vector<std::uint8_t>(64 * 48 * 3, 128)};
  io::RgbImage small{32, 48, std::vector<std::uint8_t>(32 * 48 * 3, 128)};
  io::RgbImage broken{64, 48, std::vector<std::uint8_t>(10, 0)};
  EXPECT_NO_THROW((void)stereo_points_C(image, image, calib));
  EXPECT_THROW((void)stereo_points_C(image, small, calib), std::invalid_argument);
  EXPECT_THROW((void)stereo_points_C(small, small, calib), std::invalid_argument);
  EXPECT_THROW((void)stereo_points_C(image, broken, calib), std::invalid_argument);
  EXPECT_THROW((void)stereo_points_C(io::RgbImage{}, image, calib), std::invalid_argument);
  StereoCalibration mm = calib;
  mm.baseline_m = 50.0;  // millimetres
  EXPECT_THROW((void)stereo_points_C(image, image, mm), std::invalid_argument);

  const auto bad_params = [&](auto&& change) {
    DenseCloudParams p;
    change(p);
    EXPECT_THROW((void)stereo_points_C(image, image, calib, p), std::invalid_argument);
  };
  bad_params([](DenseCloudParams& p) { p.num_disparities = 20; });
  bad_params([](DenseCloudParams& p) { p.block_size = 4; });
  bad_params([](DenseCloudParams& p) { p.max_depth_m = p.min_depth_m; });
  bad_params([](DenseCloudParams& p) { p.min_depth_m = 0.0; });
  bad_params([](DenseCloudParams& p) { p.stride_px = 0; });
  bad_params([](DenseCloudParams& p) { p.min_views = 0; });
  bad_params([](DenseCloudParams& p) { p.refine_half_size_px = 11; });
  bad_params([](DenseCloudParams& p) { p.min_correlation = 2.0; });

  io::DepthImage depth{64, 48, std::vector<float>(64 * 48, 1.0f)};
  EXPECT_EQ(depth_points_C(depth, calib).size(), 32u * 24u);
  io::DepthImage depth_mm = depth;
  for (float& z : depth_mm.depth_m) z = 1000.0f;
  EXPECT_THROW((void)depth_points_C(depth_mm, calib), std::invalid_argument);
  io::DepthImage depth_small{32, 48, std::vector<float>(32 * 48, 1.0f)};
  EXPECT_THROW((void)depth_points_C(depth_small, calib), std::invalid_argument);
  io::DepthImage depth_broken{64, 48, std::vector<float>(5, 1.0f)};
  EXPECT_THROW((void)depth_points_C(depth_broken, calib), std::invalid_argument);
}

TEST(DenseCloud, RejectsEmptyNonFiniteAndHugeInputs) {
  using vbic::testing::kHuge;
  using vbic::testing::kInf;
  using vbic::testing::kNaN;
  const StereoCalibration calib{geometry::PinholeIntrinsics::from_horizontal_fov(64, 48, 1.2), 0.05};
  const auto params_with = [](auto change) {
    DenseCloudParams p;
    change(p);
    return p;
  };
  const io::RgbImage image{64, 48, std::vector<std::uint8_t>(64 * 48 * 3, 100)};
  const io::DepthImage depth{64, 48, std::vector<float>(64 * 48, 1.0f)};
  DenseCloudBuilder builder;
  geometry::Posed sheared = geometry::Posed::Identity(), nan_pose = sheared;
  sheared.linear()(0, 1) = 0.3;
  nan_pose.translation().x() = kNaN;
  vbic::testing::expect_all_rejected({
      {"disparities 17", [&] { (void)params_with([](auto& p) { p.num_disparities = 17; }).disparity_range(calib); }, "num_disparities"},
      {"disparities 2^31-16", [&] { (void)params_with([](auto& p) { p.num_disparities = 2147483632; }).disparity_range(calib); }, "2048"},
      {"min depth 1e-300 (its disparity overflows an int)", [&] {
         (void)params_with([](auto& p) { p.min_depth_m = 1e-300; }).disparity_range(calib);
       }, "2048"},
      {"max depth 1e-3 (disparities from 16000 px)", [&] {
         (void)params_with([](auto& p) { p.min_depth_m = 1e-4; p.max_depth_m = 1e-3; }).disparity_range(calib);
       }, "2048"},
      {"min depth NaN", [&] { (void)params_with([&](auto& p) { p.min_depth_m = kNaN; }).disparity_range(calib); }, "min_depth_m"},
      {"max depth inf", [&] { (void)params_with([&](auto& p) { p.max_depth_m = kInf; }).disparity_range(calib); }, "max_depth_m"},
      {"voxel 0", [&] { DenseCloudBuilder b(params_with([](auto& p) { p.voxel_m = 0; })); }, "voxel_m"},
      {"correlation NaN", [&] { DenseCloudBuilder b(params_with([&](auto& p) { p.min_correlation = kNaN; })); }, "min_correlation"},
      {"block 12", [&] { DenseCloudBuilder b(params_with([](auto& p) { p.block_size = 12; })); }, "block_size"},
      {"stride 0", [&] { DenseCloudBuilder b(params_with([](auto& p) { p.stride_px = 0; })); }, "stride_px"},
      {"views 0", [&] { DenseCloudBuilder b(params_with([](auto& p) { p.min_views = 0; })); }, "min_views"},
      {"stereo: empty left", [&] { (void)stereo_points_C(io::RgbImage{}, image, calib); }, "left"},
      {"stereo: negative size", [&] { (void)stereo_points_C(io::RgbImage{-2, -2, std::vector<std::uint8_t>(12)}, image, calib); }, "left"},
      {"stereo: sizes differ", [&] { (void)stereo_points_C(image, io::RgbImage{32, 24, std::vector<std::uint8_t>(32 * 24 * 3)}, calib); }, "right"},
      {"stereo: bad baseline", [&] { (void)stereo_points_C(image, image, StereoCalibration{calib.intrinsics, kNaN}); }, "baseline_m"},
      {"depth: empty", [&] { (void)depth_points_C(io::DepthImage{}, calib); }, "empty"},
      {"depth: inconsistent", [&] { (void)depth_points_C(io::DepthImage{64, 48, std::vector<float>(5)}, calib); }, "inconsistent"},
      {"depth: all NaN", [&] { (void)depth_points_C(io::DepthImage{64, 48, std::vector<float>(64 * 48, std::nanf(""))}, calib); }, "valid"},
      {"add: sheared pose", [&] { builder.add({{0, 0, 1}}, sheared); }, "X_MC"},
      {"add: NaN pose", [&] { builder.add({{0, 0, 1}}, nan_pose); }, "X_MC"},
      {"add: NaN point", [&] { builder.add({{0, 0, 1}, {kNaN, 0, 1}}, geometry::Posed::Identity()); }, "point 1"},
      {"add: 1e300 point", [&] { builder.add({{0, 0, kHuge}}, geometry::Posed::Identity()); }, "point 0"},
  });
  EXPECT_EQ(builder.views(), 0);  // nothing was added
  EXPECT_TRUE(builder.build().empty());
  builder.add({}, geometry::Posed::Identity());  // a view with no points is fine
  EXPECT_EQ(builder.views(), 1);
  EXPECT_TRUE(depth_points_C(depth, calib).size() > 0);
}

}  // namespace
}  // namespace vbic::perception
