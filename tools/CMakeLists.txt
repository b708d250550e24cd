# Developer tools: accuracy sweeps and data generators (not installed).
if(TARGET vbic_test_support)
  add_executable(planner_accuracy planner_accuracy.cpp)
  target_link_libraries(planner_accuracy PRIVATE vbic::planning vbic_test_support)
  vbic_set_warnings(planner_accuracy)
endif()

# Writes a cloud sampled from one of the analytic test surfaces (data/clouds/ is made with it).
if(TARGET vbic_test_support)
  add_executable(make_synthetic_cloud make_synthetic_cloud.cpp)
  target_link_libraries(make_synthetic_cloud PRIVATE vbic::io vbic_test_support)
  vbic_set_warnings(make_synthetic_cloud)
endif()

# Writes the bundled textured target meshes (data/targets/ is made with it, see its README).
add_executable(make_targets make_targets.cpp target_texture.cpp)
target_link_libraries(make_targets PRIVATE vbic::io vbic::io_mesh)
vbic_set_warnings(make_targets)

# Renders a scan sequence around a bundled target into a vbic frame folder (the input of
# `vbic map`, tools/colmap_compare.sh and the mapping benchmarks; docs/mapping.md).
if(TARGET vbic::render)
  find_package(CLI11 REQUIRED)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc)
  add_executable(render_scan render_scan.cpp lens_warp.cpp)
  target_link_libraries(render_scan PRIVATE vbic::render vbic::io vbic::io_mesh CLI11::CLI11 opencv_core opencv_imgproc)
  vbic_set_warnings(render_scan)
endif()

# Per-ray dump of the default projection on one analytic surface (diagnosing the sweep).
if(TARGET vbic_test_support)
  add_executable(planner_rays planner_rays.cpp)
  target_link_libraries(planner_rays PRIVATE vbic::planning vbic_test_support)
  vbic_set_warnings(planner_rays)
endif()

# The data of the paper's Figs. 4 and 5 (tools/paper_figures.sh draws them): curves projected by
# fit and dp onto analytic surfaces, and one dp footpoint traced through its iterations.
if(TARGET vbic_test_support)
  add_executable(paper_projection paper_projection.cpp)
  target_link_libraries(paper_projection PRIVATE vbic::planning vbic::io vbic_test_support)
  vbic_set_warnings(paper_projection)
endif()

# Each footpoint of a `vbic run` against the true mesh (Figs. 6 and 7 of tools/paper_figures.sh).
if(TARGET vbic::scenario)
  add_executable(run_footpoint_errors run_footpoint_errors.cpp)
  target_link_libraries(run_footpoint_errors PRIVATE vbic::scenario vbic::io vbic::io_mesh)
  vbic_set_warnings(run_footpoint_errors)
endif()

# tools/paper_figures.sh --quick end to end: the figures are written at their size and print
# the runs' metrics (tests/tools/paper_figures_test.sh). The full script is a tool, not a test.
if(VBIC_BUILD_TESTS AND TARGET vbic AND TARGET run_footpoint_errors AND TARGET paper_projection)
  add_test(NAME tools.paper_figures
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/paper_figures_test.sh ${PROJECT_SOURCE_DIR}
                   $<TARGET_FILE:vbic> $<TARGET_FILE:paper_projection> $<TARGET_FILE:run_footpoint_errors>)
endif()

# The error of a `vbic map` map against the scene it was rendered from (docs/benchmarks.md).
if(TARGET vbic::scenario)
  add_executable(map_accuracy map_accuracy.cpp)
  target_link_libraries(map_accuracy PRIVATE vbic::scenario vbic::io vbic::io_mesh)
  vbic_set_warnings(map_accuracy)
endif()
