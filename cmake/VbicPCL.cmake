# PCL's own CMake package drags in all of VTK (and its broken MPI target on Debian 12), though
# vbic uses only a few PCL libraries that carry their own runtime dependencies. This finds
# those libraries and headers directly and wraps them in imported targets vbic_pcl::<lib>.
# With VBIC_PCL_OPTIONAL (the installed package's config) a missing PCL is no error.
if(VBIC_PCL_OPTIONAL)
  find_path(VBIC_PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.14)
  if(NOT VBIC_PCL_INCLUDE_DIR)
    return()
  endif()
else()
  find_path(VBIC_PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.14 REQUIRED)
endif()
foreach(lib common io io_ply kdtree search features surface octree)
  find_library(VBIC_PCL_${lib}_LIBRARY NAMES pcl_${lib})
  if(VBIC_PCL_${lib}_LIBRARY AND NOT TARGET vbic_pcl::${lib})
    add_library(vbic_pcl::${lib} UNKNOWN IMPORTED)
    set_target_properties(vbic_pcl::${lib} PROPERTIES IMPORTED_LOCATION ${VBIC_PCL_${lib}_LIBRARY})
    target_include_directories(vbic_pcl::${lib} SYSTEM INTERFACE ${VBIC_PCL_INCLUDE_DIR})
    target_link_libraries(vbic_pcl::${lib} INTERFACE Eigen3::Eigen)
  endif()
endforeach()
if(NOT VBIC_PCL_OPTIONAL AND (NOT TARGET vbic_pcl::io OR NOT TARGET vbic_pcl::common))
  message(FATAL_ERROR "PCL (libpcl-dev) not found: pcl_io and pcl_common are required")
endif()
