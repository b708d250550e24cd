cmake_minimum_required(VERSION 3.22)
project(vbic_consumer LANGUAGES CXX)
find_package(vbic 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vbic::planning)
# What a robot links: the runtime and the recordings alone (run_consumer.cmake checks its link line).
add_executable(runtime_consumer runtime_consumer.cpp)
target_link_libraries(runtime_consumer PRIVATE vbic::autonomy vbic::recording)
