# One library per module; each depends only on the modules below it (docs/architecture.md).
file(GLOB geometry_sources CONFIGURE_DEPENDS geometry/*.cpp)
vbic_add_module(geometry SOURCES ${geometry_sources} PUBLIC_DEPS Eigen3::Eigen)

file(GLOB planning_sources CONFIGURE_DEPENDS planning/*.cpp)
vbic_add_module(planning SOURCES ${planning_sources} PUBLIC_DEPS vbic::geometry)

file(GLOB robot_sources CONFIGURE_DEPENDS robot/*.cpp)
vbic_add_module(robot SOURCES ${robot_sources} PUBLIC_DEPS vbic::geometry)

file(GLOB control_sources CONFIGURE_DEPENDS control/*.cpp)
vbic_add_module(control SOURCES ${control_sources} PUBLIC_DEPS vbic::geometry vbic::robot)

# Cloud readers are our own: PCL's crash on malformed files instead of reporting them.
# Meshes come through assimp, images through OpenCV's codecs, scene files through yaml-cpp.
find_package(assimp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
file(GLOB io_sources CONFIGURE_DEPENDS io/*.cpp)
list(REMOVE_ITEM io_sources ${CMAKE_CURRENT_SOURCE_DIR}/io/mesh_io.cpp)
# io writes the planner's footpoints (footpoint_ply.hpp).
vbic_add_module(io SOURCES ${io_sources} PUBLIC_DEPS vbic::geometry vbic::planning
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs yaml-cpp)
# Mesh files (load_mesh, save_mesh_obj in io/triangle_mesh.hpp) are a library of their own, so
# that what a robot links (autonomy, recording, io's other formats) does not pull in assimp.
vbic_add_module(io_mesh SOURCES io/mesh_io.cpp PUBLIC_DEPS vbic::io PRIVATE_DEPS assimp::assimp)

# Off-screen rendering of textured meshes behind an interface, with two backends: OSMesa, and
# surfaceless EGL (OSMesa leaves Mesa in 25.1). The GL code loads every entry point from the
# context, so it links neither libGL nor libOpenGL.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
file(GLOB render_sources CONFIGURE_DEPENDS render/*.cpp)
vbic_add_module(render SOURCES ${render_sources} PUBLIC_DEPS vbic::geometry vbic::io
  PRIVATE_DEPS PkgConfig::OSMESA PkgConfig::EGL)

# The simulated world: ODE rigid bodies and contact, private to src/.
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
file(GLOB sim_sources CONFIGURE_DEPENDS sim/*.cpp)
vbic_add_module(sim SOURCES ${sim_sources} PUBLIC_DEPS vbic::geometry vbic::robot vbic::io
  PRIVATE_DEPS PkgConfig::ODE)

# Feature mapping: ORB features, stereo/RGB-D front ends, tracking and Ceres bundle adjustment.
# OpenCV and Ceres stay private to src/perception (no public header includes them).
find_package(Ceres REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d)
file(GLOB perception_sources CONFIGURE_DEPENDS perception/*.cpp)
vbic_add_module(perception SOURCES ${perception_sources} PUBLIC_DEPS vbic::geometry vbic::io
  PRIVATE_DEPS Ceres::ceres opencv_core opencv_imgproc opencv_features2d opencv_calib3d)

# What a robot runs, above the control, planning and perception it uses and below the simulator:
# the state estimate, the scan and contact setpoints, the gains. It includes no sim/ or render/
# header and links none of ODE, OSMesa, EGL or assimp (tests/autonomy/runtime_dependencies_test.sh).
file(GLOB autonomy_sources CONFIGURE_DEPENDS autonomy/*.cpp)
vbic_add_module(autonomy SOURCES ${autonomy_sources}
  PUBLIC_DEPS vbic::geometry vbic::robot vbic::control vbic::planning vbic::perception)

# Recordings in the ASL / EuRoC layout: a plant that records what the runtime reads and commands,
# and a recording as the plant for a replay. Above the runtime, below the simulator (links no ODE,
# OSMesa, EGL or assimp).
file(GLOB recording_sources CONFIGURE_DEPENDS recording/*.cpp)
vbic_add_module(recording SOURCES ${recording_sources}
  PUBLIC_DEPS vbic::geometry vbic::robot vbic::autonomy vbic::io PRIVATE_DEPS yaml-cpp)

# Ties the modules into missions: the scenario file (read here, above every module whose names
# it holds, with io's YAML reader), the closed loop in the simulated world, phases, metrics.
file(GLOB scenario_sources CONFIGURE_DEPENDS scenario/*.cpp)
vbic_add_module(scenario SOURCES ${scenario_sources}
  PUBLIC_DEPS vbic::geometry vbic::robot vbic::control vbic::planning vbic::io vbic::sim vbic::autonomy vbic::recording vbic::io_mesh
              vbic::render vbic::perception
  PRIVATE_DEPS yaml-cpp)

# The PCL adapter (include/vbic/pcl/cloud_adapter.hpp, header-only) for programs that hold their
# clouds as pcl::PointCloud: vbic::pcl brings PCL's headers and pcl_common to what links it. The
# library itself never includes PCL.
# Without PCL (libpcl-dev) there is no vbic::pcl; everything else builds.
set(VBIC_PCL_OPTIONAL ON)
include(VbicPCL)
if(TARGET vbic_pcl::common)
  add_library(vbic_pcl INTERFACE)
  add_library(vbic::pcl ALIAS vbic_pcl)
  target_link_libraries(vbic_pcl INTERFACE vbic::geometry vbic::planning vbic_pcl::common)
  set_target_properties(vbic_pcl PROPERTIES EXPORT_NAME pcl)
  install(TARGETS vbic_pcl EXPORT vbicTargets)
endif()

# vbic::vbic: every module at once, for a program that does not want to pick.
add_library(vbic_all INTERFACE)
add_library(vbic::vbic ALIAS vbic_all)
target_link_libraries(vbic_all INTERFACE vbic::geometry vbic::planning vbic::robot vbic::control vbic::io
                      vbic::io_mesh vbic::render vbic::sim vbic::perception vbic::autonomy vbic::recording
                      vbic::scenario)
set_target_properties(vbic_all PROPERTIES EXPORT_NAME vbic)
install(TARGETS vbic_all EXPORT vbicTargets)
