# Micro-benchmarks (not tests): run by hand, e.g. build/bench/adf_field_bench --seconds 3.
add_executable(adf_field_bench field_bench.cpp)
target_link_libraries(adf_field_bench PRIVATE adf::field)
adf_target_settings(adf_field_bench)
