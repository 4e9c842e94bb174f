file(GLOB adf_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/adf/*.cpp)
add_executable(adf ${adf_cli_sources})
target_link_libraries(adf PRIVATE adf::core adf::field adf::geometry adf::synth adf::bake adf::eval adf::audit adf::validate adf::app CLI11::CLI11 nlohmann_json::nlohmann_json)
adf_target_settings(adf)
# The CLI binary lives at build/adf, as the README promises.
set_target_properties(adf PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
