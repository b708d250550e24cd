find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core)  # run_threads.cpp: cv::setNumThreads
add_executable(vbic main.cpp map_command.cpp project_command.cpp render_command.cpp replay_command.cpp run_command.cpp run_output.cpp run_threads.cpp)
target_link_libraries(vbic PRIVATE vbic::planning vbic::io vbic::io_mesh vbic::perception vbic::render vbic::scenario vbic::recording CLI11::CLI11 Threads::Threads opencv_core)
# Bundled scenarios and the figure script: under share/vbic beside an installed vbic (found from the
# executable's own path, so a moved prefix works), next to the sources in a build tree.
target_compile_definitions(vbic PRIVATE VBIC_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                        VBIC_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/vbic"
                                        VBIC_INSTALL_DATA_RELDIR="${CMAKE_INSTALL_DATADIR}/vbic")
vbic_set_warnings(vbic)
install(TARGETS vbic RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
