# Kernel micro-benchmarks (perf/README.md), built with -DODEM_PERF=ON; CI does not build them.
find_package(benchmark REQUIRED)
add_executable(odem_micro micro_benchmarks.cpp)
target_link_libraries(odem_micro PRIVATE odem_device_code benchmark::benchmark)
