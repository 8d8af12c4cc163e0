# shoal_sim: the tank world (Bullet), the cameras (OSMesa), the engine and the drivers. Depends on
# the vision and controller cores for the in-process mode; they never depend on it.
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(shoal_sim ${sim_sources})
add_library(shoal::sim ALIAS shoal_sim)
target_include_directories(shoal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shoal_sim
  PUBLIC shoal::common shoal::vision shoal::controller
  PRIVATE PkgConfig::BULLET PkgConfig::OSMESA ShoalOpenCV::opencv)
