include(GoogleTest)
add_library(adf_test_support STATIC support/test_support.cpp)
target_include_directories(adf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(adf_test_support PUBLIC adf::core GTest::gtest)
target_compile_definitions(adf_test_support PUBLIC
  ADF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ADF_BINARY_DIR="${CMAKE_BINARY_DIR}")
adf_target_settings(adf_test_support)

adf_test_module(core adf::core)
# heap_test.cpp runs this probe (it re-executes itself, so it cannot be the test binary).
add_executable(adf_heap_probe core/heap_probe.cpp)
target_link_libraries(adf_heap_probe PRIVATE adf::core)
adf_target_settings(adf_heap_probe)
set_target_properties(adf_heap_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(adf_core_tests adf_heap_probe)
adf_test_module(field adf::field nlohmann_json::nlohmann_json)
# training_pass_test.cpp tests the trainer's private pass (src/field/training_pass.h).
target_include_directories(adf_field_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/field)
adf_test_module(geometry adf::geometry)
adf_test_module(synth adf::synth)
adf_test_module(bake adf::bake nlohmann_json::nlohmann_json)
adf_test_module(eval adf::eval nlohmann_json::nlohmann_json)
adf_test_module(audit adf::audit adf::validate nlohmann_json::nlohmann_json)
adf_test_module(validate adf::validate adf::synth nlohmann_json::nlohmann_json)

# Scale (adf pose, adf batch, Slurm): tests of the CLI that run the built binary.
adf_test_module(scale adf::core nlohmann_json::nlohmann_json)
if(TARGET adf_scale_tests)
  add_dependencies(adf_scale_tests adf)
  target_link_libraries(adf_scale_tests PRIVATE adf::app CLI11::CLI11)
  # option_schema_test.cpp tests the CLI's option schema (tools/adf/option_schema.h).
  target_include_directories(adf_scale_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/adf)
endif()
add_test(NAME scale/slurm_array
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scale/slurm_array_test.sh $<TARGET_FILE:adf>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test-tmp/slurm_array)
set_tests_properties(scale/slurm_array PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 240 RUN_SERIAL TRUE)

# Python (python/adf_dataset, docs/python.md): pytest under the Debian python3 that sees
# python3-numpy, -opencv, -torch, -torchvision, -pytest and -openimageio (tools/install-deps
# --test). A python3 earlier on PATH (pyenv, a venv) may not see them: /usr/bin/python3 first.
if(EXISTS /usr/bin/python3)
  set(adf_default_test_python /usr/bin/python3)
else()
  find_program(adf_default_test_python python3)
endif()
set(ADF_TEST_PYTHON "${adf_default_test_python}" CACHE FILEPATH "Python that runs the tests of python/")
if(ADF_TEST_PYTHON)
  set(adf_py_dir ${PROJECT_SOURCE_DIR}/python/tests)
  set(adf_py_out ${CMAKE_BINARY_DIR}/test-tmp/python)
  # Bakes the tiny dataset every python/ test reads (45 s of CPU), once a ctest run.
  add_test(NAME python/bake_dataset COMMAND ${ADF_TEST_PYTHON} ${adf_py_dir}/make_dataset.py $<TARGET_FILE:adf> ${adf_py_out})
  set_tests_properties(python/bake_dataset PROPERTIES FIXTURES_SETUP adf_python_dataset TIMEOUT 300
                       ENVIRONMENT PYTHONDONTWRITEBYTECODE=1)
  foreach(name values old_formats errors file_list torchvision_kitti torchvision_kitti_stereo raft docs_example)
    add_test(NAME python/${name} COMMAND ${ADF_TEST_PYTHON} ${adf_py_dir}/run.py test_${name}.py)
    set_tests_properties(python/${name} PROPERTIES FIXTURES_REQUIRED adf_python_dataset SKIP_RETURN_CODE 77
                         TIMEOUT 300 ENVIRONMENT "ADF_TEST_DATASET=${adf_py_out}/dataset;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
