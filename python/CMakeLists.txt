# The Python module: the package vbic (python/vbic/) around the extension vbic._vbic, laid out in
# the build tree as it is installed (build/python/vbic/), so PYTHONPATH=build/python imports it.
if(NOT pybind11_FOUND)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the vbic module is built for")
  endif()
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()

set(package_dir ${PROJECT_BINARY_DIR}/python/vbic)
# NO_EXTRAS: no link-time optimization of the module (it only forwards to the libraries).
pybind11_add_module(vbic_python MODULE NO_EXTRAS src/module.cpp src/mission.cpp)
set_target_properties(vbic_python PROPERTIES OUTPUT_NAME _vbic LIBRARY_OUTPUT_DIRECTORY ${package_dir})
target_link_libraries(vbic_python PRIVATE vbic::planning vbic::io vbic::perception vbic::scenario)
vbic_set_warnings(vbic_python)

set(package_files __init__.py __init__.pyi py.typed)
foreach(file ${package_files})
  configure_file(vbic/${file} ${package_dir}/${file} COPYONLY)
endforeach()

# Installed into the prefix's site directory, e.g. <prefix>/lib/python3.11/site-packages/vbic;
# the module finds vbic's libraries relative to itself.
set(VBIC_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
    CACHE STRING "Where the Python package vbic is installed, relative to the prefix")
file(RELATIVE_PATH module_to_libdir /prefix/${VBIC_PYTHON_INSTALL_DIR}/vbic /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(vbic_python PROPERTIES INSTALL_RPATH "$ORIGIN/${module_to_libdir}")
install(TARGETS vbic_python LIBRARY DESTINATION ${VBIC_PYTHON_INSTALL_DIR}/vbic)
list(TRANSFORM package_files PREPEND vbic/)
install(FILES ${package_files} DESTINATION ${VBIC_PYTHON_INSTALL_DIR}/vbic)
