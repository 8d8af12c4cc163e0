shoal_test(vision_params_test params_test.cc LIBS shoal::vision)
shoal_test(vision_test vision_test.cc LIBS shoal::vision)
shoal_test(vision_alloc_test alloc_test.cc LIBS shoal::vision)
shoal_test(vision_pitch_order_test pitch_order_test.cc LIBS shoal::vision)
