cmake_minimum_required(VERSION 3.20)
project(odem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Where the kernels run:
#   none         multicore CPU, plain OpenMP `parallel for`
#   host-device  clang-16 offload to x86_64 (an emulated device with its own memory: proves the
#                data flow of the offload path without a GPU)
#   nvptx        NVIDIA GPU: clang-16 for sm_90 (ODEM_CUDA_ARCH), or GCC 12 with -foffload=nvptx-none
set(ODEM_OFFLOAD "none" CACHE STRING "Kernel execution: none | host-device | nvptx")
set_property(CACHE ODEM_OFFLOAD PROPERTY STRINGS none host-device nvptx)
set(ODEM_CUDA_ARCH "sm_90" CACHE STRING "GPU architecture for ODEM_OFFLOAD=nvptx (clang)")
option(ODEM_NATIVE "Tune the CPU build for this machine (-march=native)" ON)
# ODEM_NATIVE=OFF builds for every CPU of the ODEM_ARCH level (a -march value): x86-64 is the
# baseline every x86-64 CPU runs (the default there), x86-64-v2 adds SSE4.2, x86-64-v3 AVX2 and
# FMA; empty leaves the compiler's default. tests/run/test_unit_install.cpp checks the binary.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(ODEM_ARCH_DEFAULT x86-64)
endif()
set(ODEM_ARCH "${ODEM_ARCH_DEFAULT}" CACHE STRING
    "-march of the CPU build with ODEM_NATIVE=OFF (x86-64, x86-64-v2, x86-64-v3; empty: default)")
option(ODEM_TESTS "Build the tests" ON)
option(ODEM_PERF "Build the kernel micro-benchmarks perf/odem_micro (needs libbenchmark-dev)" OFF)
# Sanitizers (preset `asan`: address,undefined on the CPU build); undefined behaviour is fatal, so
# a test that meets it fails. ODEM_FUZZ builds the libFuzzer targets of tests/fuzz (clang only).
set(ODEM_SANITIZE "" CACHE STRING "Sanitizers, as for -fsanitize= (e.g. address,undefined)")
option(ODEM_FUZZ "Build the libFuzzer targets (tests/fuzz; clang, with ODEM_SANITIZE)" OFF)

find_package(OpenMP REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)   # the command line (host/cli/main.cpp)
find_package(fmt REQUIRED)            # the run's progress lines (host/run/run_log.cpp)

# MPI (issue 24: one case on several ranks): ON where CMake finds an MPI for C++, and then every
# module may use it (host/common/mpi_context.h; code calls MPI under `#if ODEM_HAVE_MPI`). OFF is
# the single-process binary, which links no MPI library (tests/run_all.sh checks the asan build,
# which is OFF). odem calls the C API only: the headers of the MPI-2 C++ bindings are left out
# (MPI_CXX_SKIP_MPICXX; they were removed in MPI-3), though Open MPI's wrapper still names
# libmpi_cxx, which the clang builds record as needed (unused; g++ links --as-needed).
set(MPI_CXX_SKIP_MPICXX ON CACHE BOOL "Leave out the MPI-2 C++ bindings (odem uses the C API)")
if(NOT DEFINED ODEM_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  set(ODEM_MPI_DEFAULT ${MPI_FOUND})
endif()
option(ODEM_MPI "Build with MPI (runs on several ranks; default: ON where MPI is found)"
       ${ODEM_MPI_DEFAULT})
if(ODEM_MPI)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_FOUND)
    message(FATAL_ERROR "ODEM_MPI=ON, but CMake found no MPI for C++: install libopenmpi-dev and "
            "openmpi-bin (tests/setup.sh), or configure with -DODEM_MPI=OFF for the "
            "single-process build")
  endif()
  message(STATUS "odem: MPI ${MPI_CXX_VERSION} (${MPIEXEC_EXECUTABLE})")
else()
  message(STATUS "odem: ODEM_MPI=OFF, the single-process build")
endif()
# HDF5: with MPI the parallel library where there is one (Debian's libhdf5-openmpi-dev), so that
# every rank of a run writes its particles into one snapshot file (host/io/snapshot.h,
# ODEM_HAVE_PARALLEL_HDF5); otherwise, and without MPI, the serial one (a run on several ranks
# then gathers each snapshot to rank 0).
if(ODEM_MPI)
  set(HDF5_PREFER_PARALLEL TRUE)
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
if(ODEM_MPI AND NOT HDF5_IS_PARALLEL)
  message(STATUS "odem: HDF5 is not built for MPI: snapshots on several ranks are gathered to "
          "rank 0 (install libhdf5-openmpi-dev for one file written by every rank)")
endif()

# The CPU and emulated-device builds keep IEEE evaluation order (no FMA contraction), so their
# results agree to round-off (tests/compare_builds.sh); the GPU build may contract.
#
# ODEM_CPU_FLAGS apply to every module; ODEM_DEVICE_FLAGS only to device code (the engine module,
# which launches the kernels, and the tests and benchmarks that call kernels themselves) and to
# the link of every executable.
set(ODEM_CPU_FLAGS "")
set(ODEM_DEVICE_FLAGS "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT ODEM_OFFLOAD STREQUAL "nvptx")
  # With gcc-12-offload-nvptx installed, g++ would try to build target regions for nvptx.
  list(APPEND ODEM_CPU_FLAGS -foffload=disable)
endif()
if(ODEM_OFFLOAD STREQUAL "none")
  if(ODEM_NATIVE)
    set(ODEM_MARCH native)
  else()
    set(ODEM_MARCH "${ODEM_ARCH}")
  endif()
  if(ODEM_MARCH)
    list(APPEND ODEM_CPU_FLAGS -march=${ODEM_MARCH})
  endif()
  # -fno-math-errno: std::sqrt need not set errno, so loops with square roots vectorise (the
  # pair kernel's batch loop, kernels/loops/pair_forces.h); the results are unchanged.
  list(APPEND ODEM_CPU_FLAGS -ffp-contract=off -fno-math-errno)
elseif(ODEM_OFFLOAD STREQUAL "host-device")
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ODEM_OFFLOAD=host-device needs clang (clang++-16), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  list(APPEND ODEM_CPU_FLAGS -ffp-contract=off)
  list(APPEND ODEM_DEVICE_FLAGS -fopenmp-targets=x86_64-pc-linux-gnu)
elseif(ODEM_OFFLOAD STREQUAL "nvptx")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    list(APPEND ODEM_DEVICE_FLAGS -fopenmp-targets=nvptx64-nvidia-cuda
         --offload-arch=${ODEM_CUDA_ARCH} -Wno-unknown-cuda-version)
  elseif(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND ODEM_CPU_FLAGS -fno-stack-protector)
    list(APPEND ODEM_DEVICE_FLAGS -foffload=nvptx-none "-foffload-options=nvptx-none=-misa=sm_80 -lm -latomic")
  else()
    message(FATAL_ERROR "ODEM_OFFLOAD=nvptx needs clang++-16 or g++-12")
  endif()
else()
  message(FATAL_ERROR "ODEM_OFFLOAD must be none, host-device or nvptx (got '${ODEM_OFFLOAD}')")
endif()

# The offload runtime's plugin for this build (host/engine/offload_runtime.h): its name's prefix and the
# folder of the compiler's runtime, where odem looks for it after the dynamic loader's own search
# (clang-16's libomptarget would not look there: its plugin search ignores the executable's
# RUNPATH and RPATH). A clang executable exports its dlopen, through which the runtime's
# requests pass (host/engine/offload_runtime.cpp); GCC's libgomp finds its plugin by itself.
if(NOT ODEM_OFFLOAD STREQUAL "none")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    if(ODEM_OFFLOAD STREQUAL "nvptx")
      set(ODEM_OFFLOAD_PLUGIN_PREFIX libomptarget.rtl.cuda)
    else()
      set(ODEM_OFFLOAD_PLUGIN_PREFIX libomptarget.rtl.x86_64)
    endif()
    # clang's runtime libraries are in <prefix>/lib, its resource folder is <prefix>/lib/clang/N.
    set(runtime_file libomptarget.so)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-resource-dir
                    OUTPUT_VARIABLE resource_dir OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(runtime_path "${resource_dir}/../../${runtime_file}")
  else()
    set(ODEM_OFFLOAD_PLUGIN_PREFIX libgomp-plugin-nvptx)
    set(runtime_file libgomp-plugin-nvptx.so.1)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${runtime_file}
                    OUTPUT_VARIABLE runtime_path OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
  if(NOT IS_ABSOLUTE "${runtime_path}" OR NOT EXISTS "${runtime_path}")
    message(FATAL_ERROR "ODEM_OFFLOAD=${ODEM_OFFLOAD}: ${CMAKE_CXX_COMPILER} does not know where "
            "${runtime_file} is (install libomp-16-dev for clang-16, gcc-12-offload-nvptx for g++-12)")
  endif()
  get_filename_component(ODEM_OFFLOAD_RUNTIME_DIR "${runtime_path}" DIRECTORY)
  get_filename_component(ODEM_OFFLOAD_RUNTIME_DIR "${ODEM_OFFLOAD_RUNTIME_DIR}" REALPATH)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(ODEM_OFFLOAD_LINK_FLAGS -Wl,--export-dynamic-symbol=dlopen)
  endif()
  message(STATUS "odem: offload plugin ${ODEM_OFFLOAD_PLUGIN_PREFIX}* from ${ODEM_OFFLOAD_RUNTIME_DIR}")
endif()

# Options of all code, and those of device code on top (see ODEM_CPU_FLAGS above). The first are
# exported with the library (odem::options, "The package" below), less the optimisation level and
# the warnings, which stay the consumer's choice.
include(GNUInstallDirs)
add_library(odem_options INTERFACE)
target_compile_options(odem_options INTERFACE ${OpenMP_CXX_FLAGS} ${ODEM_CPU_FLAGS}
                       $<BUILD_INTERFACE:$<$<CONFIG:Release>:-O3>> $<BUILD_INTERFACE:-Wall>
                       $<BUILD_INTERFACE:-Wextra>)
target_link_options(odem_options INTERFACE ${OpenMP_CXX_FLAGS} ${ODEM_CPU_FLAGS}
                    ${ODEM_DEVICE_FLAGS} ${ODEM_OFFLOAD_LINK_FLAGS})
target_link_libraries(odem_options INTERFACE OpenMP::OpenMP_CXX)
target_include_directories(odem_options INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/odem>)
target_compile_definitions(odem_options INTERFACE ODEM_OFFLOAD_NAME="${ODEM_OFFLOAD}"
                           ODEM_VERSION="${PROJECT_VERSION}")
if(ODEM_MPI AND HDF5_IS_PARALLEL)
  target_compile_definitions(odem_options INTERFACE ODEM_HAVE_PARALLEL_HDF5=1)
endif()
if(ODEM_MPI)
  target_compile_definitions(odem_options INTERFACE ODEM_HAVE_MPI=1)
endif()
add_library(odem_device_options INTERFACE)
target_compile_options(odem_device_options INTERFACE ${ODEM_DEVICE_FLAGS})
if(NOT ODEM_OFFLOAD STREQUAL "none")
  target_compile_definitions(odem_device_options INTERFACE ODEM_OFFLOAD_DEVICE=1)
endif()
if(ODEM_OFFLOAD STREQUAL "nvptx")
  target_compile_definitions(odem_device_options INTERFACE ODEM_OFFLOAD_NVPTX=1)
endif()
if(ODEM_SANITIZE OR ODEM_FUZZ)
  if(NOT ODEM_OFFLOAD STREQUAL "none")
    message(FATAL_ERROR "ODEM_SANITIZE and ODEM_FUZZ need ODEM_OFFLOAD=none")
  endif()
  set(ODEM_SANITIZE_FLAGS -fno-omit-frame-pointer -fno-sanitize-recover=all)
  if(ODEM_SANITIZE)
    list(APPEND ODEM_SANITIZE_FLAGS -fsanitize=${ODEM_SANITIZE})
  endif()
  if(ODEM_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
      message(FATAL_ERROR "ODEM_FUZZ needs clang (clang++-16), not ${CMAKE_CXX_COMPILER_ID}")
    endif()
    list(APPEND ODEM_SANITIZE_FLAGS -fsanitize=fuzzer-no-link)  # coverage for the fuzzer
  endif()
  target_compile_options(odem_options INTERFACE ${ODEM_SANITIZE_FLAGS})
  target_link_options(odem_options INTERFACE ${ODEM_SANITIZE_FLAGS})
endif()

# The modules (docs/ARCHITECTURE.md). kernels/ is header-only: kernels/core, kernels/contact,
# kernels/neighbor, kernels/loops. host/ has one object library per folder, each linking only the
# modules below it:
#   cli -> run -> scene, analysis -> io -> engine -> common
# (scene, analysis and io may each use engine and common; tools/check_layout.py checks every
# #include against this rule and runs in the tests). Only the engine is device code. Objects, not
# static archives: device code in archives is fragile with clang's offload linker; odem_core
# brings every module's objects into an executable.
find_package(Python3 COMPONENTS Interpreter)
function(odem_module name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/${name}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "/host/cli/main\\.cpp$")
  add_library(odem_${name} OBJECT ${sources})
  target_link_libraries(odem_${name} PUBLIC odem_options ${ARGN})
endfunction()
odem_module(common ${HDF5_LIBRARIES})
target_include_directories(odem_common PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(odem_common PUBLIC ${HDF5_DEFINITIONS})
if(ODEM_MPI)
  target_link_libraries(odem_common PUBLIC MPI::MPI_CXX)
endif()
odem_module(engine odem_common Eigen3::Eigen)
target_link_libraries(odem_engine PRIVATE odem_device_options)
odem_module(io odem_engine nlohmann_json::nlohmann_json)
odem_module(scene odem_io tomlplusplus::tomlplusplus)
odem_module(analysis odem_engine nlohmann_json::nlohmann_json)
odem_module(run odem_scene odem_analysis fmt::fmt)
if(NOT ODEM_OFFLOAD STREQUAL "none")
  set_source_files_properties(host/engine/offload_runtime.cpp PROPERTIES COMPILE_DEFINITIONS
    "ODEM_OFFLOAD_PLUGIN_PREFIX=\"${ODEM_OFFLOAD_PLUGIN_PREFIX}\";ODEM_OFFLOAD_RUNTIME_DIR=\"${ODEM_OFFLOAD_RUNTIME_DIR}\"")
endif()
add_library(odem_core INTERFACE)
target_link_libraries(odem_core INTERFACE odem_run)
target_sources(odem_core INTERFACE
  $<TARGET_OBJECTS:odem_common> $<TARGET_OBJECTS:odem_engine> $<TARGET_OBJECTS:odem_io>
  $<TARGET_OBJECTS:odem_scene> $<TARGET_OBJECTS:odem_analysis> $<TARGET_OBJECTS:odem_run>)

# The CPU build's engine as one static library, libodem.a (odem::odem in the installed package),
# archived from the same objects: nothing is compiled twice, and odem links it. Its interface
# names every dependency itself (an object library cannot be exported). The offload builds make
# no library and link the objects: from an archive, clang-16's offload linker takes no device
# code, and the linker would leave out offload_dlopen.cpp, which nothing calls by name.
add_executable(odem host/cli/main.cpp)
if(ODEM_OFFLOAD STREQUAL "none")
  add_library(odem_library STATIC
    $<TARGET_OBJECTS:odem_common> $<TARGET_OBJECTS:odem_engine> $<TARGET_OBJECTS:odem_io>
    $<TARGET_OBJECTS:odem_scene> $<TARGET_OBJECTS:odem_analysis> $<TARGET_OBJECTS:odem_run>)
  set_target_properties(odem_library PROPERTIES OUTPUT_NAME odem EXPORT_NAME odem
                        LINKER_LANGUAGE CXX)
  target_link_libraries(odem_library PUBLIC odem_options Eigen3::Eigen HDF5::HDF5
                        nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus fmt::fmt)
  if(ODEM_MPI)
    target_link_libraries(odem_library PUBLIC MPI::MPI_CXX)
  endif()
  target_link_libraries(odem PRIVATE odem_library CLI11::CLI11)
else()
  target_link_libraries(odem PRIVATE odem_core CLI11::CLI11)
endif()

# The Python tools, found beside the binary (host/common/install_paths.h): copied into the build
# folder as they are installed, <dir>/share/odem/python beside <dir>/odem; installed with
# `cmake --install BUILD --prefix P` as P/bin/odem, P/share/odem/python, P/share/odem/cases.
file(GLOB ODEM_PYTHON_TOOLS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/python/*.py)
foreach(tool IN LISTS ODEM_PYTHON_TOOLS)
  get_filename_component(tool_name ${tool} NAME)
  configure_file(${tool} ${CMAKE_CURRENT_BINARY_DIR}/share/odem/python/${tool_name} COPYONLY)
endforeach()
# The installed binary keeps the run path to the libraries it links outside the build tree (the
# offload builds' libomptarget in the compiler's runtime folder).
set_target_properties(odem PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS odem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${ODEM_PYTHON_TOOLS} DESTINATION ${CMAKE_INSTALL_DATADIR}/odem/python)
install(DIRECTORY cases/ DESTINATION ${CMAKE_INSTALL_DATADIR}/odem/cases
        PATTERN "out" EXCLUDE PATTERN "cache" EXCLUDE PATTERN "runs" EXCLUDE)

# The package of the CPU build: `find_package(odem)` and `target_link_libraries(app PRIVATE
# odem::odem)` in another project (tests/run/test_unit_install.cpp builds one against a moved
# prefix). It installs libodem.a, the headers under include/odem in their kernels/..., host/...
# layout, and lib/cmake/odem: odemConfig.cmake (finds the dependencies again,
# cmake/odemConfig.cmake.in), its version file and the exported targets, whose paths are
# relative to the prefix.
if(ODEM_OFFLOAD STREQUAL "none")
  install(TARGETS odem_library odem_options EXPORT odemTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set_target_properties(odem_options PROPERTIES EXPORT_NAME options)
  install(DIRECTORY kernels DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/odem
          FILES_MATCHING PATTERN "*.h")
  install(DIRECTORY host DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/odem FILES_MATCHING PATTERN "*.h"
          PATTERN "python" EXCLUDE PATTERN "cli" EXCLUDE)
  set(ODEM_PACKAGE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/odem)
  install(EXPORT odemTargets NAMESPACE odem:: DESTINATION ${ODEM_PACKAGE_DIR})
  include(CMakePackageConfigHelpers)
  configure_package_config_file(cmake/odemConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/odemConfig.cmake INSTALL_DESTINATION ${ODEM_PACKAGE_DIR})
  # 0.x: a minor version may break the interface.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/odemConfigVersion.cmake
                                   COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/odemConfig.cmake
          ${CMAKE_CURRENT_BINARY_DIR}/odemConfigVersion.cmake DESTINATION ${ODEM_PACKAGE_DIR})
endif()

# Tests and benchmarks call kernels and the engine directly: device code, with the source folder
# for their data.
add_library(odem_device_code INTERFACE)
target_link_libraries(odem_device_code INTERFACE odem_core odem_device_options Eigen3::Eigen)
target_compile_definitions(odem_device_code INTERFACE ODEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

if(ODEM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(ODEM_PERF)
  add_subdirectory(perf)
endif()
if(ODEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
