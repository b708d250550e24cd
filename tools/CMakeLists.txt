# Developer tools: accuracy sweeps and data generators (not installed).
if(VBIC_BUILD_TESTS)
  add_executable(planner_accuracy planner_accuracy.cpp)
  target_link_libraries(planner_accuracy PRIVATE vbic::planning vbic_test_support)
  vbic_set_warnings(planner_accuracy)
endif()
