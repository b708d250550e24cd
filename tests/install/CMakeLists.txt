# Proves the exported package works: install vbic into a scratch prefix, then configure and
# build a separate consumer project against it with find_package(vbic), and run it.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(consumer_build ${CMAKE_CURRENT_BINARY_DIR}/consumer-build)
add_test(NAME install.consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DVBIC_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DPREFIX=${prefix}
    -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DCONSUMER_BUILD=${consumer_build}
    -DGENERATOR=${CMAKE_GENERATOR}
    -DMISSION_SCENARIO=${PROJECT_SOURCE_DIR}/tests/scenario/data/quick_half_cylinder.yaml
    "-DPYTHON=$<$<BOOL:${VBIC_BUILD_PYTHON}>:${Python_EXECUTABLE}>"
    -DPYTHON_DIR=${VBIC_PYTHON_INSTALL_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
set_tests_properties(install.consumer_find_package PROPERTIES TIMEOUT 300)
