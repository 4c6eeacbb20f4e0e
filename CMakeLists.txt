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

# Every dependency is a Debian 12 package (scripts/setup.sh installs them).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(Torch REQUIRED)

add_compile_options(-Wall -Wextra)

add_subdirectory(lib)
add_subdirectory(apps)

if(GRASPVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
