cmake_minimum_required(VERSION 3.22)
project(vbic_consumer LANGUAGES CXX)
find_package(vbic 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vbic::planning)
# What a robot links: the runtime and the recordings alone (run_consumer.cmake checks its link line).
add_executable(runtime_consumer runtime_consumer.cpp)
target_link_libraries(runtime_consumer PRIVATE vbic::autonomy vbic::recording)
# A PCL program: the adapter (vbic::pcl) when the package found PCL's libraries.
if(TARGET vbic::pcl AND TARGET vbic_pcl::common)
  add_executable(pcl_consumer pcl_consumer.cpp)
  target_link_libraries(pcl_consumer PRIVATE vbic::pcl)
endif()
