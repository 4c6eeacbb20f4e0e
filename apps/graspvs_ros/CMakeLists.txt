# graspvs_ros, the ROS 1 node (docs/ros.md): a thin app over graspvs' predictors, built against
# Debian's ROS 1 packages (roscpp, cv_bridge and the message headers, found through pkg-config;
# no catkin). GRASPVS_ROS: AUTO builds it when they are found, ON requires them, OFF skips it.
string(TOUPPER "${GRASPVS_ROS}" _ros)
if(_ros MATCHES "^(ON|1|TRUE|YES)$")
  set(_ros ON)
elseif(_ros MATCHES "^(OFF|0|FALSE|NO)$")
  set(_ros OFF)
elseif(NOT _ros STREQUAL "AUTO")
  message(FATAL_ERROR "GRASPVS_ROS must be AUTO, ON or OFF, not '${GRASPVS_ROS}'")
endif()
if(_ros STREQUAL "OFF")
  message(STATUS "graspvs_ros: not built (GRASPVS_ROS=OFF)")
  return()
endif()

set(_missing "")
pkg_check_modules(GRASPVS_ROS_DEPS QUIET IMPORTED_TARGET roscpp cv_bridge sensor_msgs geometry_msgs std_msgs)
if(NOT GRASPVS_ROS_DEPS_FOUND)
  foreach(_module roscpp cv_bridge sensor_msgs geometry_msgs std_msgs)
    pkg_check_modules(_GRASPVS_ROS_ONE QUIET ${_module})
    if(NOT _GRASPVS_ROS_ONE_FOUND)
      list(APPEND _missing "${_module}.pc")
    endif()
  endforeach()
else()
  # The messages are headers only: make sure those the node includes are there.
  foreach(_header ros/ros.h cv_bridge/cv_bridge.h sensor_msgs/Image.h sensor_msgs/image_encodings.h
                  geometry_msgs/PolygonStamped.h geometry_msgs/TwistStamped.h std_msgs/Float64MultiArray.h)
    string(MAKE_C_IDENTIFIER "GRASPVS_ROS_HEADER_${_header}" _var)
    find_path(${_var} ${_header} HINTS ${GRASPVS_ROS_DEPS_INCLUDE_DIRS})
    if(NOT ${_var})
      list(APPEND _missing "${_header}")
    endif()
  endforeach()
endif()
if(_missing)
  list(JOIN _missing ", " _missing)
  if(_ros STREQUAL "ON")
    message(FATAL_ERROR "graspvs_ros: GRASPVS_ROS=ON but Debian's ROS 1 packages are missing (${_missing}); "
                        "GRASPVS_ROS=1 scripts/setup.sh installs them, or configure with -DGRASPVS_ROS=OFF")
  endif()
  message(STATUS "graspvs_ros: not built: Debian's ROS 1 packages are missing (GRASPVS_ROS=1 scripts/setup.sh installs them); missing: ${_missing}")
  return()
endif()
message(STATUS "graspvs_ros: built (roscpp ${GRASPVS_ROS_DEPS_roscpp_VERSION}, cv_bridge ${GRASPVS_ROS_DEPS_cv_bridge_VERSION})")

add_executable(graspvs_ros main.cc node.cc params.cc)
target_link_libraries(graspvs_ros PRIVATE graspvs_torch graspvs_core PkgConfig::GRASPVS_ROS_DEPS spdlog::spdlog)
# rosconsole's logger: ros.graspvs_ros (what catkin would define), for rosconsole set / ROSCONSOLE_CONFIG_FILE.
target_compile_definitions(graspvs_ros PRIVATE ROS_PACKAGE_NAME="graspvs_ros")
# Beside build/graspvs: build/graspvs_ros.
set_target_properties(graspvs_ros PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
install(TARGETS graspvs_ros RUNTIME DESTINATION bin)
# roslaunch's view of the node (a package on ROS_PACKAGE_PATH: package.xml, the launch file and
# the wrapper the launch file runs), installed as share/graspvs_ros.
install(FILES package.xml DESTINATION share/graspvs_ros)
install(FILES launch/graspvs.launch DESTINATION share/graspvs_ros/launch)
install(PROGRAMS scripts/graspvs_ros_node DESTINATION share/graspvs_ros/scripts)
