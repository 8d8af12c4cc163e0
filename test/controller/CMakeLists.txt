shoal_test(controller_test controller_test.cc LIBS shoal::controller)
shoal_test(controller_params_test params_test.cc LIBS shoal::controller)
shoal_test(controller_closed_loop_test closed_loop_test.cc LIBS shoal::controller)
shoal_test(controller_lockstep_test lockstep_test.cc LIBS shoal::controller)
