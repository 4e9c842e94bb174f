# Compile settings for the project's own targets (never applied to dependencies).
function(adf_target_settings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual
                                           -Wdouble-promotion -Wformat=2)
  # Not -Wnull-dereference: GCC 12 at -O3 reports it inside libstdc++ for ordinary code.
  if(ADF_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# Global flags that must be consistent across all objects.
if(ADF_NATIVE)
  add_compile_options(-march=native)
endif()
if(ADF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ADF_FUZZ needs clang (libFuzzer): configure with CXX=clang++ (tools/fuzz does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(ADF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# adf_module(NAME DEPS ...): one static library per pipeline stage, built from
# src/<name>/*.cpp with public headers in include/adf/<name>/.
function(adf_module name)
  cmake_parse_arguments(ARG "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT sources)  # a stage whose sources are not written yet still configures
    set(sources ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
  endif()
  add_library(adf_${name} STATIC ${sources})
  add_library(adf::${name} ALIAS adf_${name})
  target_include_directories(adf_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/${name})
  target_link_libraries(adf_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  adf_target_settings(adf_${name})
endfunction()

# adf_test_module(NAME DEPS ...): one gtest executable per stage from tests/<name>/*_test.cpp,
# registered with ctest as <name>/<Suite>.<Test>.
# Per-test timeout in seconds (a test's TIMEOUT property, which ctest --timeout does not
# override). It catches hangs: the longest test (field/Trainer.RandomBackgroundLearnsTransparency)
# takes 213-285 s on a 2-core Zen 1 VM, and an ASan build runs 2-3x slower (tools/test
# --sanitize sets 1800).
set(ADF_TEST_TIMEOUT 600 CACHE STRING "Per-test timeout of the gtest suites, seconds")

function(adf_test_module name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(adf_${name}_tests ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp)
  target_include_directories(adf_${name}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(adf_${name}_tests PRIVATE ${ARGN} adf_test_support GTest::gtest)
  adf_target_settings(adf_${name}_tests)
  gtest_discover_tests(adf_${name}_tests TEST_PREFIX "${name}/" DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${ADF_TEST_TIMEOUT})
endfunction()
