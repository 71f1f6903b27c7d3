# Benchmarks (Google Benchmark): measured numbers, never pass/fail tests.
# One binary per bench/*_bench.cc.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(bench_source ${benches})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE org_core org_dataset org_sim org_detect org_eval org_calib org_capture benchmark::benchmark)
endforeach()
