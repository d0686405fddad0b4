# Every tests/test_unit_*.cpp and tests/test_physics_*.cpp is one GoogleTest executable, labelled
# `unit` or `physics` for CTest (`ctest -L physics`). Tests run from tests/ so they find tests/data.
# Each test runs on one OpenMP thread, since CTest runs several at once on the machine's cores
# (tests of thread-count independence set their thread counts themselves).
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB ODEM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${ODEM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_unit_")
    set(label unit)
  elseif(name MATCHES "^test_physics_")
    set(label physics)
  else()
    message(FATAL_ERROR "${src}: test files are named test_unit_*.cpp or test_physics_*.cpp")
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE odem_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ODEM_BINARY="$<TARGET_FILE:odem>")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT OMP_NUM_THREADS=1
                       WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} DISCOVERY_TIMEOUT 60)
endforeach()
