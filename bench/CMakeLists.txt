# Benchmarks (Google Benchmark). Each reports ratios against the baseline measured in the same
# run; the figures and the command that produced them are in docs/benchmarks.md.
find_package(benchmark REQUIRED)

add_executable(bench_aim bench_aim.cpp)
target_link_libraries(bench_aim PRIVATE pantilt::core pantilt::sim benchmark::benchmark)

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE pantilt::render)

add_executable(bench_calibrate bench_calibrate.cpp)
target_link_libraries(bench_calibrate PRIVATE pantilt::calib pantilt::sim)

add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE pantilt::vision pantilt::render pantilt::calib)
