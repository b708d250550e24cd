find_package(benchmark REQUIRED)

# Speed of the planner's projection (Google Benchmark); accuracy is in tools/planner_accuracy.
add_executable(bench_projection bench_projection.cpp)
target_link_libraries(bench_projection PRIVATE vbic::planning vbic_test_support benchmark::benchmark)
vbic_set_warnings(bench_projection)

# Frames per second of the off-screen renderer and the simulated cameras.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE vbic::render vbic_test_support benchmark::benchmark)
vbic_set_warnings(bench_render)

# Baselines from PCL, side by side with the planner on the same rays: k-nearest tangent-plane
# normals (pcl::NormalEstimation) and a moving-least-squares surface (pcl::MLSResult)
# intersected with the ray. PCL stays in this program.
set(VBIC_PCL_OPTIONAL ON)  # without PCL (libpcl-dev) the baselines are left out, the rest builds
include(VbicPCL)
if(TARGET vbic_pcl::features AND TARGET vbic_pcl::kdtree AND TARGET vbic_pcl::search AND TARGET vbic_pcl::surface)
  add_executable(bench_pcl_baselines bench_pcl_baselines.cpp)
  target_link_libraries(bench_pcl_baselines PRIVATE vbic::planning vbic_test_support benchmark::benchmark
                        vbic_pcl::surface vbic_pcl::features vbic_pcl::search vbic_pcl::kdtree vbic_pcl::common)
  # PCL's headers are not ours to keep warning-free.
  target_compile_options(bench_pcl_baselines PRIVATE -w)
endif()

# Cost of one controller step and the simulated closed loop's real-time factor.
add_executable(bench_control bench_control.cpp)
target_link_libraries(bench_control PRIVATE vbic::scenario vbic_test_support benchmark::benchmark)
vbic_set_warnings(bench_control)

# Per-frame cost of the feature mapping by stage (front end, tracking, local BA), on a scan
# rendered in-process (docs/benchmarks.md "Feature mapping").
if(TARGET vbic::perception AND TARGET vbic::render)
  add_executable(bench_mapping bench_mapping.cpp)
  target_link_libraries(bench_mapping PRIVATE vbic::perception vbic::render vbic::io vbic::io_mesh vbic_test_support
                        benchmark::benchmark)
  target_compile_definitions(bench_mapping PRIVATE VBIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  vbic_set_warnings(bench_mapping)
endif()

# Closest points on the true target: the loop over every triangle against the triangle
# hierarchy, on the bundled targets and a 100 k-triangle sphere (docs/benchmarks.md "Ground truth").
add_executable(bench_ground_truth bench_ground_truth.cpp)
target_link_libraries(bench_ground_truth PRIVATE vbic::scenario vbic::io benchmark::benchmark)
target_compile_definitions(bench_ground_truth PRIVATE VBIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
vbic_set_warnings(bench_ground_truth)
