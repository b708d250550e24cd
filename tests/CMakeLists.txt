find_package(GTest REQUIRED)
include(GoogleTest)

# vbic_test_support (the synthetic surfaces with known truth) is tests/support/, added by the
# top-level CMakeLists.txt for the benchmarks and tools too.

# One test program per module; a test file per public header, mirroring its path.
foreach(module geometry planning robot control autonomy recording io render sim scenario perception pcl)
  file(GLOB_RECURSE module_tests CONFIGURE_DEPENDS ${module}/*_test.cpp)
  if(module_tests AND TARGET vbic::${module})
    add_executable(vbic_${module}_tests ${module_tests})
    target_link_libraries(vbic_${module}_tests PRIVATE vbic::${module} vbic_test_support
                          GTest::gtest GTest::gtest_main)
    vbic_set_warnings(vbic_${module}_tests)
    gtest_discover_tests(vbic_${module}_tests DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endif()
endforeach()

# Perception tests render their image sequences in-process; the library itself never links render.
if(TARGET vbic_perception_tests AND TARGET vbic::render)
  target_link_libraries(vbic_perception_tests PRIVATE vbic::render vbic::io)
endif()
# The rectifier's tests project their ground truth with OpenCV's own lens models.
if(TARGET vbic_perception_tests)
  find_package(OpenCV REQUIRED COMPONENTS core calib3d)
  target_link_libraries(vbic_perception_tests PRIVATE opencv_core opencv_calib3d)
endif()

# The autonomy tests close the loop around the simulated IMU and world (the plant), which the
# library itself never links; the script checks that it does not.
if(TARGET vbic_autonomy_tests)
  target_link_libraries(vbic_autonomy_tests PRIVATE vbic::sim vbic::scenario)
endif()
# The recording tests record a flight of the simulated plant and replay it without one.
if(TARGET vbic_recording_tests)
  target_link_libraries(vbic_recording_tests PRIVATE vbic::sim vbic::scenario)
endif()
# The PCL tests write files with PCL's own writers for vbic's readers.
if(TARGET vbic_pcl_tests)
  include(VbicPCL)
  target_link_libraries(vbic_pcl_tests PRIVATE vbic::io vbic_pcl::io)
endif()
add_test(NAME autonomy.runtime_dependencies
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/autonomy/runtime_dependencies_test.sh
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:vbic_autonomy> $<TARGET_FILE:vbic_recording>)

add_subdirectory(install)
add_subdirectory(fuzz)

# The Python module under pytest (tests/python/), imported from the build tree: the mission's
# tests apart so that the two run side by side, each with its own temporary folder; no cache or
# bytecode written into the sources. With the CLI built, the projection is checked against it.
if(VBIC_BUILD_PYTHON)
  set(python_env PYTHONPATH=${PROJECT_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python)  # pytest makes --basetemp, not its parent
  if(VBIC_BUILD_APPS)
    list(APPEND python_env VBIC_CLI=$<TARGET_FILE:vbic>)
  endif()
  foreach(part bindings mission)
    if(part STREQUAL "mission")
      set(selection tests/python/test_mission.py)
    else()
      set(selection tests/python --ignore=tests/python/test_mission.py)
    endif()
    add_test(NAME python.${part}
             COMMAND ${Python_EXECUTABLE} -m pytest ${selection} -q -p no:cacheprovider
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/python/${part}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.${part} PROPERTIES ENVIRONMENT "${python_env}" TIMEOUT 300)
  endforeach()
endif()

if(VBIC_BUILD_APPS)
  # The scripts run vbic themselves; under the sanitizers they get the launcher wrapped around it.
  set(vbic_under_test $<TARGET_FILE:vbic>)
  if(VBIC_TEST_LAUNCHER)
    set(vbic_under_test ${CMAKE_CURRENT_BINARY_DIR}/launch/vbic)
    file(GENERATE OUTPUT ${vbic_under_test}
         CONTENT "#!/bin/sh\nexec '${VBIC_TEST_LAUNCHER}' '$<TARGET_FILE:vbic>' \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE)
  endif()
  if(VBIC_BUILD_TOOLS)  # its cloud comes from tools/make_synthetic_cloud
    add_test(NAME cli.project COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/cli_test.sh
                                      ${vbic_under_test} $<TARGET_FILE:make_synthetic_cloud>)
  endif()
  add_test(NAME cli.render COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/render_cli_test.sh
                                   ${vbic_under_test} ${PROJECT_SOURCE_DIR})
  add_test(NAME cli.map COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/map_cli_test.sh
                                ${vbic_under_test} ${PROJECT_SOURCE_DIR})
  add_test(NAME cli.run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/run_cli_test.sh
                                ${vbic_under_test} ${PROJECT_SOURCE_DIR})
  # A tiny campaign through GNU parallel and the collector (tools/campaign); two runs at a time.
  add_test(NAME campaign.parallel COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign/campaign_test.sh
                                  ${vbic_under_test} ${PROJECT_SOURCE_DIR})
  set_tests_properties(campaign.parallel PROPERTIES PROCESSORS 2 TIMEOUT 300)
endif()
