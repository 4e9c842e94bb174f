# Micro-benchmarks (not tests): run by hand, e.g. build/bench/adf_field_bench --seconds 3.
add_executable(adf_field_bench field_bench.cpp)
target_link_libraries(adf_field_bench PRIVATE adf::field CLI11::CLI11)
adf_target_settings(adf_field_bench)

# Hybrid vs field rendering, midpoint depth vs exact depth:
#   build/bench/adf_render_bench MODEL CAMERAS [--scene SCENE] (see the file's header).
add_executable(adf_render_bench render_bench.cpp)
target_link_libraries(adf_render_bench PRIVATE adf::geometry CLI11::CLI11)
adf_target_settings(adf_render_bench)

# Extracted mesh vs a ground-truth mesh (Chamfer figures):
#   build/bench/adf_mesh_bench MESH TRUE_MESH [--model MODEL].
add_executable(adf_mesh_bench mesh_bench.cpp)
target_link_libraries(adf_mesh_bench PRIVATE adf::geometry CLI11::CLI11)
adf_target_settings(adf_mesh_bench)

# Bake throughput (pairs/s, time per stage), field vs hybrid renderer:
#   build/bench/adf_bake_bench --model MODEL --pairs 3 --width 640 --height 480.
add_executable(adf_bake_bench bake_bench.cpp)
target_link_libraries(adf_bake_bench PRIVATE adf::bake adf::geometry CLI11::CLI11)
adf_target_settings(adf_bake_bench)

# Two registrations of one capture (adf pose against a reference run or adf synth's exact poses):
#   build/bench/adf_pose_compare REFERENCE CANDIDATE.
add_executable(adf_pose_compare pose_compare.cpp)
target_link_libraries(adf_pose_compare PRIVATE adf::core CLI11::CLI11)
adf_target_settings(adf_pose_compare)
