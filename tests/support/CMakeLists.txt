# Synthetic analytic surfaces with known ground truth, shared by tests, benchmarks and tools
# (added by the top-level CMakeLists.txt whenever one of them is built; needs no GoogleTest).
file(GLOB support_sources CONFIGURE_DEPENDS *.cpp)
add_library(vbic_test_support STATIC ${support_sources})
target_include_directories(vbic_test_support PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(vbic_test_support PUBLIC vbic::geometry vbic::io vbic::io_mesh)
set_target_properties(vbic_test_support PROPERTIES POSITION_INDEPENDENT_CODE ON)
vbic_set_warnings(vbic_test_support)
