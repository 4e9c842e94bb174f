include(GoogleTest)
add_library(adf_test_support STATIC support/test_support.cpp)
target_include_directories(adf_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(adf_test_support PUBLIC adf::core GTest::gtest)
target_compile_definitions(adf_test_support PUBLIC
  ADF_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ADF_BINARY_DIR="${CMAKE_BINARY_DIR}")
adf_target_settings(adf_test_support)

adf_test_module(core adf::core)
adf_test_module(field adf::field)
adf_test_module(geometry adf::geometry)
adf_test_module(synth adf::synth)
adf_test_module(bake adf::bake)
adf_test_module(eval adf::eval nlohmann_json::nlohmann_json)
