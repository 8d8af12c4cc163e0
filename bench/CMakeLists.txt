# Google Benchmark suites, one file per module.
shoal_benchmark(bench_messages messages_bench.cc LIBS shoal::common)
shoal_benchmark(bench_bus bus_bench.cc LIBS shoal::common)
shoal_benchmark(bench_vision vision_bench.cc LIBS shoal::vision)
shoal_benchmark(bench_controller controller_bench.cc LIBS shoal::controller)
if(SHOAL_BUILD_SIM)
  shoal_benchmark(bench_physics physics_bench.cc LIBS shoal::sim)
  shoal_benchmark(bench_render render_bench.cc LIBS shoal::sim)
endif()
