# Whole-job benchmarks: they run the budvln binary.
add_executable(budvln_bench_apps distributed_bench.cc)
target_link_libraries(budvln_bench_apps PRIVATE budvln::core benchmark::benchmark nlohmann_json::nlohmann_json)
target_compile_definitions(budvln_bench_apps PRIVATE BUDVLN_BINARY="$<TARGET_FILE:budvln>")
add_dependencies(budvln_bench_apps budvln)
budvln_apply_flags(budvln_bench_apps)
