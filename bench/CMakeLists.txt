# One Google Benchmark program per bench/<name>_bench.cpp; adding a file needs no CMake edit.
# Figures in docs/BENCHMARKS.md come from these: build, then run build/bench/<name>_bench.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE gnm_eval gnm_policy gnm_mapping gnm_robots gnm_core
                                        benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE GNM_BENCH_TMP="${CMAKE_BINARY_DIR}/bench-tmp"
                                                GNM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
