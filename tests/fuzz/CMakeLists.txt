# libFuzzer targets, one for every reader of user input (docs/fuzzing.md). Configured by
# tools/fuzz in its own build folder (clang, -DADF_FUZZ=ON): every object there carries the
# fuzzer's coverage and ASan + UBSan. A target compiles the reader's own source file where its
# stage would pull in more (bake: Embree, CGAL), so that the fuzz build stays small.
set(bake_dir ${PROJECT_SOURCE_DIR}/src/bake)
set(audit_dir ${PROJECT_SOURCE_DIR}/src/audit)

add_library(adf_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(adf_fuzz_support PUBLIC adf::core)
adf_target_settings(adf_fuzz_support)

# adf_fuzz_target(NAME SOURCES... LIBS ...): the executable adf_fuzz_NAME from fuzz_NAME.cpp.
function(adf_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(adf_fuzz_${name} fuzz_${name}.cpp ${ARG_SOURCES})
  target_link_libraries(adf_fuzz_${name} PRIVATE adf_fuzz_support ${ARG_LIBS})
  target_link_options(adf_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  adf_target_settings(adf_fuzz_${name})
  set_property(GLOBAL APPEND PROPERTY ADF_FUZZ_TARGETS adf_fuzz_${name})
endfunction()

adf_fuzz_target(transforms_json LIBS adf::core)
adf_fuzz_target(colmap_text LIBS adf::core)
adf_fuzz_target(colmap_binary LIBS adf::core)
adf_fuzz_target(checkpoint LIBS adf::field)
adf_fuzz_target(pairs_file SOURCES ${bake_dir}/pose_pairs.cpp LIBS adf::field nlohmann_json::nlohmann_json)
set(flow_io ${bake_dir}/flow_io.cpp ${bake_dir}/png16.cpp)
set(disparity_io ${bake_dir}/disparity_io.cpp ${bake_dir}/disparity.cpp)
set(flow_libs adf::core OpenImageIO::OpenImageIO)
adf_fuzz_target(flow_kitti_png SOURCES ${flow_io} LIBS ${flow_libs})
adf_fuzz_target(flow_flo SOURCES ${flow_io} LIBS ${flow_libs})
adf_fuzz_target(flow_pfm SOURCES ${flow_io} LIBS ${flow_libs})
adf_fuzz_target(disparity_kitti_png SOURCES ${flow_io} ${disparity_io} LIBS ${flow_libs})
adf_fuzz_target(disparity_pfm SOURCES ${flow_io} ${disparity_io} LIBS ${flow_libs})
adf_fuzz_target(manifest SOURCES ${audit_dir}/audit_dataset.cpp ${bake_dir}/masks.cpp ${flow_io} ${disparity_io}
                LIBS ${flow_libs} nlohmann_json::nlohmann_json)

# adf_fuzz_seeds OUT: the seed corpora, written by the project's own writers.
add_executable(adf_fuzz_seeds write_seeds.cpp ${flow_io} ${disparity_io})
target_link_libraries(adf_fuzz_seeds PRIVATE adf_fuzz_support adf::field ${flow_libs})
adf_target_settings(adf_fuzz_seeds)

get_property(fuzz_targets GLOBAL PROPERTY ADF_FUZZ_TARGETS)
add_custom_target(adf_fuzz DEPENDS ${fuzz_targets} adf_fuzz_seeds)
