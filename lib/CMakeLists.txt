# The layering check (cmake/check_layers.cmake): a build whose includes point up the order fails
# before anything compiles.
add_custom_target(check_layers
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/check_layers.cmake
  COMMENT "Checking that includes follow the layer order"
  VERBATIM)

# graspvs_core: everything that needs no LibTorch (geometry, data, configs, pictures).
# Kept apart so that its users compile in seconds, not in LibTorch's ~20 s per file.
add_library(graspvs_core
  graspvs/common/error.cc
  graspvs/common/rng.cc
  graspvs/common/files.cc
  graspvs/common/partial_folder.cc
  graspvs/common/progress.cc
  graspvs/common/yaml_keys.cc
  graspvs/common/stats.cc
  graspvs/geometry/rectangle.cc
  graspvs/geometry/pose.cc
  graspvs/geometry/camera.cc
  graspvs/data/cornell.cc
  graspvs/data/splits.cc
  graspvs/data/crops.cc
  graspvs/data/summary.cc
  graspvs/data/grasp_batches.cc
  graspvs/data/augment.cc
  graspvs/data/image_io.cc
  graspvs/data/png_decode.cc
  graspvs/data/resize_area.cc
  graspvs/data/procedural.cc
  graspvs/data/vs_scene.cc
  graspvs/data/vs_dataset.cc
  graspvs/data/vs_make.cc
  graspvs/data/vs_batches.cc
  graspvs/data/shard.cc
  graspvs/train/launch.cc
  graspvs/train/cv_compare.cc
  graspvs/models/options.cc
  graspvs/models/checkpoint_meta.cc
  graspvs/data/grasp_codec.cc
  graspvs/config/config.cc
  graspvs/config/defaults.cc
  graspvs/config/train_options.cc
  graspvs/config/grasp_config.cc
  graspvs/config/vs_config.cc
  graspvs/viz/overlay.cc
  graspvs/viz/plot.cc
  graspvs/sim/servo.cc
  graspvs/sim/servo_report.cc
  graspvs/sim/sim_config.cc
  graspvs/sim/grasp_bench.cc
  graspvs/sim/onpolicy.cc
  graspvs/serve/window.cc
  graspvs/serve/stream.cc
)
target_include_directories(graspvs_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(graspvs_core
  PUBLIC ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp Threads::Threads
  PRIVATE spdlog::spdlog PkgConfig::ISAL)
target_compile_definitions(graspvs_core PUBLIC GRASPVS_VERSION="${PROJECT_VERSION}")
# ResizeArea is bit-identical to OpenCV's only if each multiply and add is rounded on its own.
set_source_files_properties(graspvs/data/resize_area.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_compile_features(graspvs_core PUBLIC cxx_std_17)  # for what links it, installed too
add_dependencies(graspvs_core check_layers)
if(GRASPVS_SANITIZE)
  # An instrumented library needs the sanitizer runtimes in whatever links it, installed too.
  target_link_options(graspvs_core INTERFACE -fsanitize=${GRASPVS_SANITIZE})
endif()

if(GRASPVS_FUZZ)
  return()  # the fuzz build: the torch-free library alone
endif()

# graspvs_torch: what links LibTorch (models, optimiser, trainer, evaluation, inference).
add_library(graspvs_torch
  graspvs/models/trunk.cc
  graspvs/models/batch_scope.cc
  graspvs/models/precision.cc
  graspvs/models/grasp_net.cc
  graspvs/models/vs_nets.cc
  graspvs/models/correlation.cc
  graspvs/models/checkpoint.cc
  graspvs/models/tensor_io.cc
  graspvs/optim/nadam.cc
  graspvs/train/trainer.cc
  graspvs/train/data_parallel.cc
  graspvs/train/checkpoint.cc
  graspvs/train/hooks.cc
  graspvs/train/run.cc
  graspvs/train/grasp_train.cc
  graspvs/train/vs_loss.cc
  graspvs/train/grasp_loss.cc
  graspvs/train/vs_train.cc
  graspvs/train/cv.cc
  graspvs/eval/grasp_eval.cc
  graspvs/eval/vs_eval.cc
  graspvs/serve/grasp_predictor.cc
  graspvs/serve/grasp_engine.cc
  graspvs/serve/conv_chain.cc
  graspvs/serve/vs_engine.cc
  graspvs/serve/vs_predictor.cc
  graspvs/serve/vs_predictor_checkpoint.cc
  graspvs/serve/runtime.cc
)
target_link_libraries(graspvs_torch PUBLIC graspvs_core ${TORCH_LIBRARIES} PRIVATE spdlog::spdlog ZLIB::ZLIB)
# Data-parallel training (train/data_parallel.cc): c10d's ProcessGroupGloo is in libtorch_cpu, its
# inline parts call Gloo itself (Debian's libgloo-dev, the libgloo LibTorch links).
find_library(GLOO_LIBRARY gloo REQUIRED)
target_link_libraries(graspvs_torch PRIVATE ${GLOO_LIBRARY})
# The fast paths' oneDNN binding (CMakeLists.txt found oneDNN), or its stand-in without oneDNN.
# Only serve/onednn.cc includes oneDNN's headers; the link carries over to what links graspvs_torch.
if(GRASPVS_WITH_ONEDNN)
  target_sources(graspvs_torch PRIVATE graspvs/serve/onednn.cc)
  target_link_libraries(graspvs_torch PRIVATE DNNL::dnnl)
else()
  target_sources(graspvs_torch PRIVATE graspvs/serve/onednn_none.cc)
endif()
target_compile_options(graspvs_torch PRIVATE ${TORCH_CXX_FLAGS})
# LibTorch's headers, parsed once: about half of each file's 20-40 s compile was parsing them
# (the LibTorch test binary has its own, tests/CMakeLists.txt).
target_precompile_headers(graspvs_torch PRIVATE <torch/torch.h>)
target_sources(graspvs_torch PRIVATE graspvs/serve/http_service.cc)
target_link_libraries(graspvs_torch PRIVATE PkgConfig::HTTPLIB)
# graspvs export: TorchScript and the weights file through LibTorch, ONNX through libonnx.
target_sources(graspvs_torch PRIVATE graspvs/serve/export.cc graspvs/serve/export_onnx.cc)
target_link_libraries(graspvs_torch PRIVATE onnx)

# --- graspvs as a C++ library (docs/export.md): `cmake --install build --prefix P` puts the two
# static archives, the public headers (not the *_internal.h ones) and a CMake package into P, so
# that a consumer's find_package(graspvs) gives graspvs::graspvs (both libraries), graspvs::core
# and graspvs::torch. tests/package/install_and_consume.sh builds examples/predict against it.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(graspvs_core PROPERTIES EXPORT_NAME core)
set_target_properties(graspvs_torch PROPERTIES EXPORT_NAME torch)
add_library(graspvs_lib INTERFACE)
target_link_libraries(graspvs_lib INTERFACE graspvs_core graspvs_torch)
set_target_properties(graspvs_lib PROPERTIES EXPORT_NAME graspvs)
add_library(graspvs::core ALIAS graspvs_core)
add_library(graspvs::torch ALIAS graspvs_torch)
add_library(graspvs::graspvs ALIAS graspvs_lib)
install(TARGETS graspvs_core graspvs_torch graspvs_lib EXPORT graspvsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY graspvs/ DESTINATION include/graspvs
  FILES_MATCHING PATTERN "*.h" PATTERN "*_internal.h" EXCLUDE)
set(_graspvs_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/graspvs)
# The package's find_dependency() calls, from what the two archives link (static: the private
# links too): a pattern for each library target and the find that defines it for a consumer. A
# link that matches none stops the configure here, so that the installed package cannot quietly
# lose a dependency: add its row.
set(_graspvs_dep_table
  "^opencv_"                 "OpenCV COMPONENTS core imgproc imgcodecs videoio"
  "^Eigen3::"                "Eigen3 NO_MODULE"
  "^nlohmann_json::"         "nlohmann_json"
  "^yaml-cpp$"               "yaml-cpp"
  "^Threads::"               "Threads"
  "^ZLIB::"                  "ZLIB"
  "^spdlog::"                "spdlog"
  "^(torch|torch_library)$"  "Torch"
  "^DNNL::"                  "dnnl 2 CONFIG"
  "^onnx(_proto)?$"          "ONNX"
  "^PkgConfig::HTTPLIB$"     "PKGCONFIG HTTPLIB cpp-httplib"
  "^PkgConfig::ISAL$"        "PKGCONFIG ISAL libisal"
  "^(graspvs_|/)"            "")  # ours, and libraries named by their path (LibTorch's libc10.so)
set(GRASPVS_FIND_DEPENDENCIES "")
set(_graspvs_found "")
foreach(_tgt graspvs_core graspvs_torch)
  get_target_property(_links ${_tgt} LINK_LIBRARIES)
  get_target_property(_ilinks ${_tgt} INTERFACE_LINK_LIBRARIES)
  foreach(_lib IN LISTS _links _ilinks)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" _lib "${_lib}")
    if(_lib STREQUAL "" OR _lib MATCHES "-NOTFOUND$")
      continue()
    endif()
    set(_find "?")
    set(_rows ${_graspvs_dep_table})
    while(_rows)
      list(POP_FRONT _rows _pattern _args)
      if(_lib MATCHES "${_pattern}")
        set(_find "${_args}")
        break()
      endif()
    endwhile()
    if(_find STREQUAL "?")
      message(FATAL_ERROR "lib/CMakeLists.txt: ${_tgt} links ${_lib}, which the installed package "
                          "would not find: add its find_dependency() to _graspvs_dep_table")
    endif()
    if(_find STREQUAL "" OR "${_find}" IN_LIST _graspvs_found)
      continue()
    endif()
    list(APPEND _graspvs_found "${_find}")
    if(_find MATCHES "^PKGCONFIG ([^ ]+) (.+)$")  # a pkg-config module's PkgConfig::<prefix>
      string(APPEND GRASPVS_FIND_DEPENDENCIES
        "find_dependency(PkgConfig)\n"
        "if(NOT TARGET PkgConfig::${CMAKE_MATCH_1})\n"
        "  pkg_check_modules(${CMAKE_MATCH_1} QUIET IMPORTED_TARGET ${CMAKE_MATCH_2})\n"
        "  if(NOT ${CMAKE_MATCH_1}_FOUND)\n"
        "    set(graspvs_FOUND FALSE)\n"
        "    set(graspvs_NOT_FOUND_MESSAGE \"graspvs needs the pkg-config module ${CMAKE_MATCH_2}\")\n"
        "    return()\n"
        "  endif()\n"
        "endif()\n")
    else()
      string(APPEND GRASPVS_FIND_DEPENDENCIES "find_dependency(${_find})\n")
    endif()
  endforeach()
endforeach()
install(EXPORT graspvsTargets NAMESPACE graspvs:: DESTINATION ${_graspvs_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/graspvsConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/graspvsConfig.cmake INSTALL_DESTINATION ${_graspvs_cmake_dir})
# 0.x: a minor release may change the interface.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/graspvsConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/graspvsConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/graspvsConfigVersion.cmake
  DESTINATION ${_graspvs_cmake_dir})
