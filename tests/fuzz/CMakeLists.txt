# libFuzzer targets (ODEM_FUZZ=ON, preset `fuzz`): not tests of their own, so not globbed by
# tests/CMakeLists.txt; tests/run_all.sh runs them for a bounded time.
add_executable(fuzz_case_file fuzz_case_file.cpp)
target_link_libraries(fuzz_case_file PRIVATE odem_device_code)
target_link_options(fuzz_case_file PRIVATE -fsanitize=fuzzer)
