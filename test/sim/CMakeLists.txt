# One test executable per *_test.cc (physics_test.cc tests world.cc and forces.cc, ...).
file(GLOB sim_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(f ${sim_tests})
  get_filename_component(name ${f} NAME_WE)
  shoal_test(sim_${name} ${f} LIBS shoal::sim ShoalOpenCV::opencv)
endforeach()
