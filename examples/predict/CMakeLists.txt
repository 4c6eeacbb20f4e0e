# A program that uses graspvs as an installed library (docs/export.md); not part of the main build:
#   cmake --install build --prefix /opt/graspvs
#   cmake -S examples/predict -B /tmp/predict -G Ninja -DCMAKE_PREFIX_PATH=/opt/graspvs
#   cmake --build /tmp/predict && /tmp/predict/predict_example runs/quick/iw datasets/cornell-sample/pcd0100r.png
cmake_minimum_required(VERSION 3.25)
project(graspvs_predict_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(graspvs REQUIRED)
add_executable(predict_example main.cc)
target_link_libraries(predict_example PRIVATE graspvs::graspvs)
