# One library per module; each depends only on the modules below it (docs/architecture.md).
find_package(nanoflann REQUIRED)

file(GLOB geometry_sources CONFIGURE_DEPENDS geometry/*.cpp)
vbic_add_module(geometry SOURCES ${geometry_sources} PUBLIC_DEPS Eigen3::Eigen)

file(GLOB planning_sources CONFIGURE_DEPENDS planning/*.cpp)
vbic_add_module(planning SOURCES ${planning_sources}
  PUBLIC_DEPS vbic::geometry PRIVATE_DEPS nanoflann::nanoflann)

file(GLOB robot_sources CONFIGURE_DEPENDS robot/*.cpp)
vbic_add_module(robot SOURCES ${robot_sources} PUBLIC_DEPS vbic::geometry)

file(GLOB control_sources CONFIGURE_DEPENDS control/*.cpp)
vbic_add_module(control SOURCES ${control_sources} PUBLIC_DEPS vbic::geometry vbic::robot)

# Cloud readers are our own: PCL's crash on malformed files instead of reporting them.
file(GLOB io_sources CONFIGURE_DEPENDS io/*.cpp)
vbic_add_module(io SOURCES ${io_sources} PUBLIC_DEPS vbic::geometry)
