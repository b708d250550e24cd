find_package(benchmark REQUIRED)

# Speed of the planner's projection (Google Benchmark); accuracy is in tools/planner_accuracy.
add_executable(bench_projection bench_projection.cpp)
target_link_libraries(bench_projection PRIVATE vbic::planning vbic_test_support benchmark::benchmark)
vbic_set_warnings(bench_projection)

# Baseline: PCL's k-nearest tangent-plane normals (pcl::NormalEstimation), time and accuracy
# side by side with the planner's normals at the same footpoints. PCL stays in this program.
include(VbicPCL)
if(TARGET vbic_pcl::features AND TARGET vbic_pcl::kdtree AND TARGET vbic_pcl::search)
  add_executable(bench_normals_pcl bench_normals_pcl.cpp)
  target_link_libraries(bench_normals_pcl PRIVATE vbic::planning vbic_test_support benchmark::benchmark
                        vbic_pcl::features vbic_pcl::search vbic_pcl::kdtree vbic_pcl::common)
  # PCL's headers are not ours to keep warning-free.
  target_compile_options(bench_normals_pcl PRIVATE -w)
endif()
