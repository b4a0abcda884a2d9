# Benchmarks (Google Benchmark). Each reports ratios against the baseline measured in the same
# run; the figures and the command that produced them are in docs/benchmarks.md.
find_package(benchmark REQUIRED)

add_executable(bench_aim bench_aim.cpp)
target_link_libraries(bench_aim PRIVATE pantilt::core pantilt::sim benchmark::benchmark)

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE pantilt::render)

add_executable(bench_calibrate bench_calibrate.cpp)
target_link_libraries(bench_calibrate PRIVATE pantilt::calib pantilt::pipeline pantilt::sim)

add_executable(bench_bundle bench_bundle.cpp)
target_link_libraries(bench_bundle PRIVATE pantilt::calib pantilt::pipeline pantilt::sim pantilt::vision)

add_executable(bench_servo_maps bench_servo_maps.cpp)
target_link_libraries(bench_servo_maps PRIVATE pantilt::calib pantilt::pipeline pantilt::sim pantilt::eval)

add_executable(bench_closed_loop bench_closed_loop.cpp)
target_link_libraries(bench_closed_loop PRIVATE pantilt::eval pantilt::capture pantilt::pipeline pantilt::render)

add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE pantilt::vision pantilt::render pantilt::calib pantilt::pipeline)

# The firmware's round trips on the simulated board (needs the ELF and libsimavr).
if(TARGET pantilt_fwsim)
  add_executable(bench_firmware bench_firmware.cpp)
  target_include_directories(bench_firmware PRIVATE ${PROJECT_SOURCE_DIR}/firmware/pantilt)
  target_link_libraries(bench_firmware PRIVATE pantilt::fwsim pantilt::device)
  target_compile_definitions(bench_firmware PRIVATE PT_FIRMWARE_ELF="${PANTILT_FIRMWARE_ELF}")
  add_dependencies(bench_firmware pantilt_firmware)
endif()

add_executable(bench_tracking bench_tracking.cpp)
target_link_libraries(bench_tracking PRIVATE pantilt::capture pantilt::eval pantilt::pipeline)
