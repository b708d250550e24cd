cmake_minimum_required(VERSION 3.22)
project(vbic_consumer LANGUAGES CXX)
# The components asked for are checked (run_consumer.cmake asks for one that does not exist).
find_package(vbic 0.1 REQUIRED COMPONENTS planning perception autonomy recording scenario)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vbic::planning)
# The feature mapper's module alone (OpenCV and Ceres private to it).
add_executable(perception_consumer perception_consumer.cpp)
target_link_libraries(perception_consumer PRIVATE vbic::perception)
# The scenario file and the mission above every module, through the umbrella vbic::vbic.
add_executable(scenario_consumer scenario_consumer.cpp)
target_link_libraries(scenario_consumer PRIVATE vbic::vbic)
add_executable(scenario_only_consumer scenario_consumer.cpp)
target_link_libraries(scenario_only_consumer PRIVATE vbic::scenario)
file(WRITE ${CMAKE_BINARY_DIR}/package_version.txt "${vbic_VERSION}")
# What a robot links: the runtime and the recordings alone (run_consumer.cmake checks its link line).
add_executable(runtime_consumer runtime_consumer.cpp)
target_link_libraries(runtime_consumer PRIVATE vbic::autonomy vbic::recording)
# A PCL program: the adapter (vbic::pcl) when the package found PCL's libraries.
if(TARGET vbic::pcl AND TARGET vbic_pcl::common)
  add_executable(pcl_consumer pcl_consumer.cpp)
  target_link_libraries(pcl_consumer PRIVATE vbic::pcl)
endif()
