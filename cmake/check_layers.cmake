# The layering of lib/graspvs (docs/architecture.md): every include points down this order, and
# a header named *_internal.h is included only from its own folder (and its tests).
# Run by the build (the check_layers target, before the libraries) as
#   cmake -DSOURCE_DIR=<repo> -P cmake/check_layers.cmake
set(GRASPVS_LAYERS common geometry models optim data config viz serve sim eval train)

if(NOT SOURCE_DIR)
  message(FATAL_ERROR "check_layers: pass -DSOURCE_DIR=<the repository>")
endif()
file(GLOB_RECURSE _files RELATIVE "${SOURCE_DIR}"
     "${SOURCE_DIR}/lib/graspvs/*.h" "${SOURCE_DIR}/lib/graspvs/*.cc"
     "${SOURCE_DIR}/apps/*.h" "${SOURCE_DIR}/apps/*.cc"
     "${SOURCE_DIR}/tests/*.h" "${SOURCE_DIR}/tests/*.cc")
set(_errors "")
foreach(_file IN LISTS _files)
  # The includer's layer: lib/graspvs/<layer>/..., tests/<layer>/... (a test sits on what it
  # tests, and may use that folder's internals), apps/... (above every layer).
  set(_own "")
  set(_rank 1000)
  if(_file MATCHES "^lib/graspvs/([a-z_]+)/")
    set(_own "${CMAKE_MATCH_1}")
    list(FIND GRASPVS_LAYERS "${_own}" _rank)
    if(_rank EQUAL -1)
      string(APPEND _errors "  ${_file}: folder '${_own}' is not in the layer order (cmake/check_layers.cmake)\n")
      continue()
    endif()
  elseif(_file MATCHES "^tests/([a-z_]+)/")
    set(_own "${CMAKE_MATCH_1}")
  endif()
  file(STRINGS "${SOURCE_DIR}/${_file}" _includes REGEX "^[ \t]*#[ \t]*include[ \t]+\"graspvs/")
  foreach(_line IN LISTS _includes)
    if(NOT _line MATCHES "\"graspvs/([a-z_]+)/([^\"]+)\"")
      continue()
    endif()
    set(_to "${CMAKE_MATCH_1}")
    set(_header "${CMAKE_MATCH_2}")
    list(FIND GRASPVS_LAYERS "${_to}" _to_rank)
    if(_to_rank EQUAL -1)
      string(APPEND _errors "  ${_file}: includes graspvs/${_to}/${_header}, a folder not in the layer order\n")
    elseif(_to_rank GREATER _rank)
      string(APPEND _errors "  ${_file}: ${_own} includes graspvs/${_to}/${_header}, a higher layer\n")
    endif()
    if(_header MATCHES "_internal\\.h$" AND NOT _to STREQUAL _own)
      string(APPEND _errors "  ${_file}: includes graspvs/${_to}/${_header}, internal to ${_to}/\n")
    endif()
  endforeach()
endforeach()
if(_errors)
  string(REPLACE ";" " -> " _order "${GRASPVS_LAYERS}")
  message(FATAL_ERROR "Includes against the layer order (${_order}):\n${_errors}")
endif()
