cmake_minimum_required(VERSION 3.25)
project(graspvs VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GRASPVS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRASPVS_WITH_ONEDNN "Fast inference paths on oneDNN primitives (libdnnl-dev); OFF: LibTorch's ops" ON)
option(GRASPVS_FUZZ "Build only the torch-free library and the libFuzzer targets (clang; scripts/fuzz.sh)" OFF)
if(GRASPVS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRASPVS_FUZZ needs clang (libFuzzer): configure with CMAKE_CXX_COMPILER=clang++-14")
  endif()
  set(GRASPVS_WITH_ONEDNN OFF)
  set(GRASPVS_BUILD_TESTS OFF)
endif()
# The ROS 1 node (apps/graspvs_ros, docs/ros.md): AUTO builds it when Debian's ROS 1 packages
# are there, ON requires them, OFF leaves it out.
set(GRASPVS_ROS AUTO CACHE STRING "Build the ROS 1 node graspvs_ros: AUTO (when Debian's ROS 1 packages are found), ON or OFF")
set_property(CACHE GRASPVS_ROS PROPERTY STRINGS AUTO ON OFF)
set(GRASPVS_SANITIZE "" CACHE STRING "Build instrumented: a -fsanitize list such as address,undefined (scripts/sanitize.sh)")

# Every dependency is a Debian 12 package (scripts/setup.sh installs them).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # CRC-32 of checkpoint weights
find_package(PkgConfig REQUIRED)
# PNG decoding 2-3x faster than OpenCV's (data/png_decode.h): Debian's libisal-dev (igzip).
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
if(NOT GRASPVS_FUZZ)
  find_package(Torch REQUIRED)
  # graspvs serve's HTTP server: Debian's libcpp-httplib-dev (a compiled library: its flags,
  # which select the TLS and compression parts it was built with, come from pkg-config).
  pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  # graspvs export --format onnx: Debian's libonnx-dev, the libonnx that LibTorch itself links.
  find_package(ONNX REQUIRED)
endif()

# oneDNN for the fast inference paths (lib/graspvs/serve/onednn.h): libdnnl-dev's headers and
# CMake config, linked to the libdnnl.so.2 that LibTorch itself loads. Two oneDNNs in one process
# (a LibTorch with its own copy, or another libdnnl on the path) would each keep their own
# threads, caches and CPU dispatch: refuse that rather than build it.
if(GRASPVS_WITH_ONEDNN)
  find_package(dnnl 2 CONFIG)
  if(NOT dnnl_FOUND)
    message(FATAL_ERROR "oneDNN 2.x not found: install libdnnl-dev (scripts/setup.sh does), "
                        "or configure with -DGRASPVS_WITH_ONEDNN=OFF (LibTorch's slower ops)")
  endif()
  get_target_property(_graspvs_dnnl DNNL::dnnl LOCATION)
  get_target_property(_graspvs_torch_cpu torch_cpu LOCATION)
  execute_process(COMMAND ldd "${_graspvs_torch_cpu}" OUTPUT_VARIABLE _graspvs_ldd RESULT_VARIABLE _graspvs_rc)
  if(_graspvs_rc EQUAL 0 AND _graspvs_ldd MATCHES "libdnnl\\.so\\.2 => ([^ \t\n]+)")
    file(REAL_PATH "${CMAKE_MATCH_1}" _graspvs_torch_dnnl)
  else()
    set(_graspvs_torch_dnnl "none (a LibTorch without a shared libdnnl.so.2)")
  endif()
  file(REAL_PATH "${_graspvs_dnnl}" _graspvs_dnnl)
  if(NOT _graspvs_dnnl STREQUAL _graspvs_torch_dnnl)
    message(FATAL_ERROR "oneDNN: libdnnl-dev's library is ${_graspvs_dnnl}, LibTorch's "
                        "(${_graspvs_torch_cpu}) is ${_graspvs_torch_dnnl}: the process would load two. "
                        "Use the oneDNN LibTorch was built with, or -DGRASPVS_WITH_ONEDNN=OFF")
  endif()
  message(STATUS "oneDNN ${dnnl_VERSION}: ${_graspvs_dnnl}, the one LibTorch loads")
endif()

add_compile_options(-Wall -Wextra)
if(GRASPVS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(GRASPVS_SANITIZE)
  # Our code instrumented; LibTorch, OpenCV and the rest stay as Debian built them.
  # Undefined behaviour stops the test that hit it rather than printing and going on.
  add_compile_options(-fsanitize=${GRASPVS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${GRASPVS_SANITIZE})
  message(STATUS "graspvs: instrumented with -fsanitize=${GRASPVS_SANITIZE}")
endif()

add_subdirectory(lib)
if(GRASPVS_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()
add_subdirectory(apps)

if(GRASPVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
