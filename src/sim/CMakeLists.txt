# shoal_sim: the tank world (Bullet), the cameras (OSMesa), the engine and the drivers. Depends on
# the vision and controller cores for the in-process mode; they never depend on it.
file(GLOB sim_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(shoal_sim ${sim_sources})
add_library(shoal::sim ALIAS shoal_sim)
target_include_directories(shoal_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# OSMesa: headers only; render_gl.cc opens the library when the first Renderer is made, so that
# runs without rendered cameras do not load it (and LLVM with it). PNG snapshots use libpng.
target_include_directories(shoal_sim PRIVATE ${OSMESA_INCLUDE_DIRS})
target_compile_definitions(shoal_sim PRIVATE SHOAL_OSMESA_LIBDIR="${OSMESA_LIBDIR}")
target_link_libraries(shoal_sim
  PUBLIC shoal::common shoal::vision shoal::controller
  PRIVATE PkgConfig::BULLET PNG::PNG ${CMAKE_DL_LIBS})
# The renderer's per-texel pass is written for the vectoriser (structure of arrays, selects):
# GCC's -O2 cost model leaves it scalar, sqrtf's errno keeps it so, and so does trapping math,
# which forbids computing both sides of a select. The results are the same IEEE operations.
set_source_files_properties(renderer.cc PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
