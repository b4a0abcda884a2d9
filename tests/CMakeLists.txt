# Tests: GoogleTest, one executable per target under test. Every test checks numbers against
# known truth (the presets in pantilt/sim).
find_package(GTest REQUIRED)
include(GoogleTest)

# LABELS slow: Monte Carlo, rendering and live-loop tests, which the asan pass of scripts/test
# skips. With PANTILT_BUILD_SLOW_TESTS off (the asan preset) they are not even built by default:
# their executables are left out of `all` and their tests are not registered.
option(PANTILT_BUILD_SLOW_TESTS "Build and register the tests labelled slow" ON)
# GLUE: a test that drives the tools or parses files, no numeric work: -O0 (pantilt_glue).
function(pantilt_add_test name)
  cmake_parse_arguments(ARG "GLUE" "" "SOURCES;LIBRARIES;LABELS" ${ARGN})
  set(skipped FALSE)
  if("slow" IN_LIST ARG_LABELS AND NOT PANTILT_BUILD_SLOW_TESTS)
    set(skipped TRUE)
    add_executable(${name} EXCLUDE_FROM_ALL ${ARG_SOURCES})
  else()
    add_executable(${name} ${ARG_SOURCES})
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBRARIES} GTest::gtest_main)
  if(ARG_GLUE)
    pantilt_glue(TARGETS ${name})
  endif()
  if(skipped)
    return()
  elseif(ARG_LABELS)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES LABELS "${ARG_LABELS}")
  else()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST)
  endif()
endfunction()

# geometry_test runs the kernel with ceres::Jet too (Ceres' headers only).
pantilt_add_test(core_test
  SOURCES core/rotation_axis_test.cpp core/servo_map_test.cpp core/pinhole_camera_test.cpp
          core/pan_tilt_model_test.cpp core/aim_test.cpp core/geometry_test.cpp core/pointing_error_test.cpp
  LIBRARIES pantilt::core pantilt::sim Ceres::ceres)

pantilt_add_test(io_test GLUE
  SOURCES io/atomic_file_test.cpp io/calibration_file_test.cpp io/camera_file_test.cpp io/urdf_test.cpp
  LIBRARIES pantilt::io pantilt::sim ${OpenCV_LIBS})
target_compile_definitions(io_test PRIVATE PANTILT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
target_link_libraries(io_test PRIVATE PkgConfig::TINYXML2)

if(PANTILT_BUILD_APPS)
  pantilt_add_test(apps_test GLUE
    SOURCES apps/pt_aim_test.cpp
    LIBRARIES pantilt::io pantilt::sim)
  target_compile_definitions(apps_test PRIVATE PT_AIM_PATH="$<TARGET_FILE:pt_aim>")
  add_dependencies(apps_test pt_aim)

  pantilt_add_test(pt_sim_test GLUE
    SOURCES apps/pt_sim_test.cpp
    LIBRARIES pantilt::io pantilt::sim)
  target_compile_definitions(pt_sim_test PRIVATE PT_SIM_PATH="$<TARGET_FILE:pt_sim>")
  add_dependencies(pt_sim_test pt_sim)

  pantilt_add_test(pt_calibrate_test GLUE
    SOURCES apps/pt_calibrate_test.cpp
    LIBRARIES pantilt::io ${OpenCV_LIBS})
  target_compile_definitions(pt_calibrate_test PRIVATE PT_SIM_PATH="$<TARGET_FILE:pt_sim>"
    PT_CALIBRATE_PATH="$<TARGET_FILE:pt_calibrate>" PT_AIM_PATH="$<TARGET_FILE:pt_aim>")
  add_dependencies(pt_calibrate_test pt_sim pt_calibrate pt_aim)

  # The camera files against OpenCV's own Python reader and writer (python3-opencv; Debian's
  # python3, PANTILT_PYTHON3).
  add_test(NAME CameraFile.OpenCvPythonWritesWhatPtCalibrateReadsAndReadsWhatItExports
    COMMAND ${PANTILT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/python/opencv_camera_file_test.py
      $<TARGET_FILE:pt_sim> $<TARGET_FILE:pt_calibrate> ${CMAKE_CURRENT_BINARY_DIR}/opencv_camera_file)
  # The calibration file against PyYAML and cv2.FileStorage (python3-yaml, python3-opencv).
  add_test(NAME CalibrationFile.PyYamlAndOpenCvReadItAlike
    COMMAND ${PANTILT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/python/calibration_file_parsers_test.py
      $<TARGET_FILE:pt_sim> $<TARGET_FILE:pt_calibrate> ${CMAKE_CURRENT_BINARY_DIR}/calibration_file_parsers)

  pantilt_add_test(pt_eval_test GLUE
    SOURCES apps/pt_eval_test.cpp
    LIBRARIES ${OpenCV_LIBS})
  target_compile_definitions(pt_eval_test PRIVATE PT_EVAL_PATH="$<TARGET_FILE:pt_eval>" PT_SIM_PATH="$<TARGET_FILE:pt_sim>"
                                                PT_CHECK_PATH="$<TARGET_FILE:pt_check>")
  add_dependencies(pt_eval_test pt_eval pt_sim pt_check)

  pantilt_add_test(pt_calibrate_images_test GLUE
    SOURCES apps/pt_calibrate_images_test.cpp
    LIBRARIES pantilt::io pantilt::vision
    LABELS slow)
  target_compile_definitions(pt_calibrate_images_test PRIVATE PT_SIM_PATH="$<TARGET_FILE:pt_sim>"
    PT_CALIBRATE_PATH="$<TARGET_FILE:pt_calibrate>")
  add_dependencies(pt_calibrate_images_test pt_sim pt_calibrate)
endif()

# The public headers include only what their targets provide (check_header_deps.cmake): the
# rules come from the targets' public link dependencies, walked transitively; private ones
# ($<LINK_ONLY:...> of a static library) do not count.
function(pantilt_public_names target out)
  set(seen "")
  set(stack ${target})
  set(names "")
  while(stack)
    list(POP_FRONT stack t)
    if(t IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${t})
    if(t MATCHES "^pantilt(_|::)(.+)$")
      list(APPEND names ${CMAKE_MATCH_2})
    elseif(t MATCHES "^opencv_")
      list(APPEND names opencv2)
    elseif(t STREQUAL "Ceres::ceres")
      list(APPEND names ceres)
    elseif(t STREQUAL "yaml-cpp")
      list(APPEND names yaml-cpp)
    elseif(t STREQUAL "PkgConfig::LIBSERIAL")
      list(APPEND names libserial)
    elseif(t STREQUAL "PkgConfig::SIMAVR")
      list(APPEND names simavr)
    elseif(t STREQUAL "PkgConfig::OPENNI2")
      list(APPEND names OpenNI.h)
    endif()
    if(TARGET ${t})
      get_target_property(links ${t} INTERFACE_LINK_LIBRARIES)
      foreach(link IN LISTS links)
        if(link AND NOT link MATCHES "^\\$<LINK_ONLY:")
          list(APPEND stack ${link})
        endif()
      endforeach()
    endif()
  endwhile()
  list(REMOVE_DUPLICATES names)
  set(${out} ${names} PARENT_SCOPE)
endfunction()
set(header_rules "")
foreach(module core io sim vision render calib pipeline report device capture eval view fwsim pantilt)
  if(TARGET pantilt_${module})
    pantilt_public_names(pantilt_${module} names)
    string(APPEND header_rules "set(allowed_${module} \"${names}\")\n")
  endif()
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/header_rules.cmake "${header_rules}")
add_test(NAME PublicHeaders.IncludeOnlyWhatTheirTargetsProvide
  COMMAND ${CMAKE_COMMAND} -DRULES=${CMAKE_CURRENT_BINARY_DIR}/header_rules.cmake
    -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include -P ${CMAKE_CURRENT_SOURCE_DIR}/check_header_deps.cmake)

# The Python module (pytest, tests/python/module/): the build tree's module against the build
# tree's tools, one ctest test per file so they run in parallel. Under the sanitizers the
# module needs their runtimes loaded first into Debian's python3 (LD_PRELOAD), and Python's own
# allocations at exit are not leaks of ours.
if(TARGET pantilt_python AND PANTILT_BUILD_APPS)
  set(python_environment
    PYTHONPATH=${PROJECT_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/python/module
    PANTILT_APPS=${PROJECT_BINARY_DIR}/apps
    PANTILT_BUILD_DIR=${PROJECT_BINARY_DIR}
    PANTILT_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    PYTHONDONTWRITEBYTECODE=1
    PANTILT_FIRMWARE_ELF=$<$<TARGET_EXISTS:pt_fwsim>:${PANTILT_FIRMWARE_ELF}>)
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_environment LD_PRELOAD=${asan}:${ubsan} ASAN_OPTIONS=detect_leaks=0)
  endif()
  foreach(suite core io calibrate calibrate_images sim_device live track examples stub)
    add_test(NAME Python.${suite}
      COMMAND ${PANTILT_PYTHON3} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/module/test_${suite}.py)
    set_tests_properties(Python.${suite} PROPERTIES ENVIRONMENT "${python_environment}")
  endforeach()
  set_tests_properties(Python.calibrate_images Python.live Python.track PROPERTIES LABELS slow)
  set_tests_properties(Python.stub PROPERTIES LABELS packaging)
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
    # The asan pass's longest (58 and 31 s on 2 cores, 6 and 7 s in dev), and declared last: ctest
    # starts the costliest first, so that they do not run alone at the pass's end (~25 s of it).
    set_tests_properties(Python.examples Python.calibrate PROPERTIES COST 1000)
  endif()
  add_dependencies(pantilt_python pt_aim pt_sim pt_calibrate pt_check)
endif()

# The installed package works for its users (install_and_consume.cmake): CMake consumers of
# everything and of the core component alone (the other packages hidden), pkg-config consumers,
# the firmware, the Python module.
set(installed_python "")
if(TARGET pantilt_python)
  set(installed_python -DPYTHON_DIR=${PANTILT_PYTHON_INSTALL_DIR} -DPYTHON=${PANTILT_PYTHON3})
endif()
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DCORE_CONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer_core
    -DEXAMPLE_SOURCE=${PROJECT_SOURCE_DIR}/examples/cpp/aim_from_file.cpp
    -DFIRMWARE=${PANTILT_BUILD_FIRMWARE}
    ${installed_python}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_and_consume
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_FLAGS=${CMAKE_CXX_FLAGS}
    -DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
# Packaging, not memory: the asan pass leaves it to the dev pass.
set_tests_properties(install_and_consume PROPERTIES LABELS packaging)

# The figures README.md and docs/ print are the tools' own (scripts/figures: each marked table
# rerun and compared within its noise; the slow ones are left to `scripts/figures --check --slow`).
if(PANTILT_BUILD_APPS AND PANTILT_PYTHON3)
  add_test(NAME Docs.DocumentedFiguresAreTheToolsOwn
    COMMAND ${PANTILT_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/figures --check --build ${PROJECT_BINARY_DIR})
  set_tests_properties(Docs.DocumentedFiguresAreTheToolsOwn PROPERTIES LABELS docs)
endif()

# The Debian package (package_deb.sh): cpack makes it, apt resolves it and, where the test may
# install packages, installs, uses and removes it. It may run beside the others: they use the
# build tree's tools, module and packages (PATH, PYTHONPATH, CMAKE_PREFIX_PATH and
# PKG_CONFIG_PATH point there first), never /usr's.
add_test(NAME Package.DebInstallsWithAptAndRemovesCleanly
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_deb.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package_deb
          ${PROJECT_SOURCE_DIR} $<IF:$<TARGET_EXISTS:pt_fwsim>,ON,OFF>)
set_tests_properties(Package.DebInstallsWithAptAndRemovesCleanly PROPERTIES LABELS packaging)

# The report's layout over every preset and image size (report/report_layout_test.cpp).
pantilt_add_test(report_test
  SOURCES report/report_layout_test.cpp
  LIBRARIES pantilt::report pantilt::pipeline pantilt::sim)

pantilt_add_test(capture_test
  SOURCES capture/session_test.cpp
  LIBRARIES pantilt::capture pantilt::render)

pantilt_add_test(capture_render_test
  SOURCES capture/session_render_test.cpp
  LIBRARIES pantilt::capture pantilt::render
  LABELS slow)

pantilt_add_test(capture_tracking_test
  SOURCES capture/tracking_test.cpp
  LIBRARIES pantilt::capture pantilt::sim)

pantilt_add_test(capture_tracking_sim_test
  SOURCES capture/tracking_sim_test.cpp
  LIBRARIES pantilt::capture pantilt::sim
  LABELS slow)

pantilt_add_test(eval_test
  SOURCES eval/targeting_test.cpp
  LIBRARIES pantilt::eval pantilt::pipeline pantilt::render)

pantilt_add_test(eval_check_test
  SOURCES eval/check_test.cpp
  LIBRARIES pantilt::eval pantilt::pipeline pantilt::render pantilt::capture
  LABELS slow)

pantilt_add_test(eval_working_range_test
  SOURCES eval/working_range_test.cpp
  LIBRARIES pantilt::eval pantilt::render
  LABELS slow)

pantilt_add_test(sim_test
  SOURCES sim/scenario_test.cpp io/dataset_test.cpp
  LIBRARIES pantilt::render)
target_compile_definitions(sim_test PRIVATE PANTILT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

pantilt_add_test(render_test
  SOURCES sim/render_test.cpp
  LIBRARIES pantilt::render pantilt::vision
  LABELS slow)

pantilt_add_test(calib_test
  SOURCES calib/calibrate_test.cpp
  LIBRARIES pantilt::calib pantilt::pipeline pantilt::sim)

# Noise-free recovery over many rigs: accuracy, many solves; the dev pass only.
pantilt_add_test(calib_recovery_test
  SOURCES calib/recovery_test.cpp
  LIBRARIES pantilt::calib pantilt::pipeline pantilt::sim
  LABELS slow)

# The internal pieces of pantilt::calib, each on its own: its cost functions (header-only, from
# src/calib/), FitCovariance, the servo-map fit, noise learning's loop and the fit statistics
# (in pantilt_calib, a static library: linked, not compiled a second time).
pantilt_add_test(calib_internal_test
  SOURCES calib/cost_functions_test.cpp calib/servo_map_fit_test.cpp calib/noise_learning_test.cpp
          calib/fit_statistics_test.cpp
  LIBRARIES pantilt::calib pantilt::core pantilt::sim Ceres::ceres)

# A calibration that does not fit says why (misfits, the held quantity to blame), and correct
# sweeps say nothing: a culprit search a case; the dev pass only.
pantilt_add_test(calib_diagnosis_test
  SOURCES calib/diagnosis_test.cpp
  LIBRARIES pantilt::calib pantilt::pipeline pantilt::sim pantilt::vision
  LABELS slow)

pantilt_add_test(calib_monte_carlo_test
  SOURCES calib/monte_carlo_test.cpp
  LIBRARIES pantilt::calib pantilt::pipeline pantilt::sim
  LABELS slow)

pantilt_add_test(vision_test
  SOURCES vision/board_detection_test.cpp vision/corner_order_test.cpp vision/corners_3d_test.cpp
  LIBRARIES pantilt::vision pantilt::sim)

pantilt_add_test(vision_dataset_test
  SOURCES vision/dataset_corners_test.cpp vision/corner_covariance_test.cpp
  LIBRARIES pantilt::vision pantilt::render
  LABELS slow)

# The firmware's protocol and command logic, compiled for the host from firmware/pantilt.
pantilt_add_test(firmware_protocol_test
  SOURCES firmware/protocol_test.cpp
  LIBRARIES pantilt::device)
target_include_directories(firmware_protocol_test PRIVATE ${PROJECT_SOURCE_DIR}/firmware/pantilt)

# The same code under libFuzzer (clang), run for a bounded number of inputs as a test.
find_program(PANTILT_CLANGXX clang++)
if(PANTILT_CLANGXX AND PANTILT_BUILD_SLOW_TESTS)
  set(fuzz_sources ${CMAKE_CURRENT_SOURCE_DIR}/firmware/protocol_fuzz.cpp ${PROJECT_SOURCE_DIR}/firmware/pantilt/protocol.cpp)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/firmware_protocol_fuzzer
    COMMAND ${PANTILT_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined
            -I${PROJECT_SOURCE_DIR}/firmware/pantilt ${fuzz_sources} -o ${CMAKE_CURRENT_BINARY_DIR}/firmware_protocol_fuzzer
    DEPENDS ${fuzz_sources} ${PROJECT_SOURCE_DIR}/firmware/pantilt/protocol.h
    COMMENT "libFuzzer target of the firmware protocol")
  add_custom_target(firmware_protocol_fuzz ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/firmware_protocol_fuzzer)
  add_test(NAME FirmwareProtocol.Fuzz
    COMMAND ${CMAKE_CURRENT_BINARY_DIR}/firmware_protocol_fuzzer -runs=100000 -max_len=256 -seed=1)
  # Already under AddressSanitizer and UBSan: the asan pass of scripts/test skips it.
  set_tests_properties(FirmwareProtocol.Fuzz PROPERTIES LABELS slow)

  # The file readers (tests/io/file_readers_fuzz.cpp), from seeds of each file kind (the first
  # byte picks the reader): 20,000 inputs a test run; docs/reliability.md has the longer run.
  set(reader_sources ${CMAKE_CURRENT_SOURCE_DIR}/io/file_readers_fuzz.cpp)
  foreach(file atomic_file calibration_file camera_file csv_reader dataset image_info yaml_reader)
    list(APPEND reader_sources ${PROJECT_SOURCE_DIR}/src/io/${file}.cpp)
  endforeach()
  # The core's compiled parts the calibration reader calls (its uncertainty in SI units).
  list(APPEND reader_sources ${PROJECT_SOURCE_DIR}/src/core/pointing_error.cpp ${PROJECT_SOURCE_DIR}/src/core/projection_uncertainty.cpp)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/file_readers_fuzzer
    COMMAND ${PANTILT_CLANGXX} -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -DEIGEN_MALLOC_ALREADY_ALIGNED=1
            -I${PROJECT_SOURCE_DIR}/include -I${PROJECT_BINARY_DIR}/include -I${PROJECT_SOURCE_DIR}/src/io -I/usr/include/eigen3
            ${reader_sources} -lyaml-cpp -o ${CMAKE_CURRENT_BINARY_DIR}/file_readers_fuzzer
    DEPENDS ${reader_sources}
    COMMENT "libFuzzer target of the file readers")
  add_custom_target(file_readers_fuzz ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/file_readers_fuzzer)
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/file_readers_corpus)
  file(MAKE_DIRECTORY ${corpus})
  file(READ ${PROJECT_SOURCE_DIR}/examples/paper-rig.yaml paper_rig)
  # CMake strings hold no NUL: the calibration reader is byte 5 (5 % 5 = 0).
  foreach(reader 1 2 3 4 5)
    string(ASCII ${reader} reader_${reader})
  endforeach()
  file(WRITE ${corpus}/calibration "${reader_5}${paper_rig}")
  file(WRITE ${corpus}/rig "${reader_1}format: pantilt-dataset/1\ncamera:\n  width: 640\n  height: 480\n  fx: 500\n  fy: 500\n"
       "  cx: 319.5\n  cy: 239.5\nboard:\n  cols: 10\n  rows: 7\n  square_m: 0.1\nservo:\n  pan_rest_us: 1500\n"
       "  tilt_rest_us: 1500\n  pan_gain_rad_per_us: 0.0015\n  tilt_gain_rad_per_us: 0.0015\n")
  file(WRITE ${corpus}/frames "${reader_2}frame,pan_us,tilt_us,color,depth,station\n0,1500,1500,color/a.png,,0\n1,1612.5,1500,,,1\n")
  file(WRITE ${corpus}/corners "${reader_3}frame,row,col,x_m,y_m,z_m\n0,0,0,0.1,-0.2,2\n1,2,3,0.1,0.2,1.5e0\n")
  file(WRITE ${corpus}/camera "${reader_4}image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
       "  data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, 1]\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
       "  data: [0.1, -0.01, 0, 0, 0]\n")
  # Issue 29: OpenCV's own camera file (header and tags), and anchors and aliases, which every
  # reader refuses before building a node (a nested alias bomb would take hours to walk).
  file(WRITE ${corpus}/camera_opencv "${reader_4}%YAML:1.0\n---\nimage_width: 1280\nimage_height: 720\n"
       "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 642, 0, 646.2, 0, 640.5, 361.7, 0, 0, 1 ]\n"
       "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ -0.27, 0.085, 0.0009, -0.0006, 0 ]\n")
  file(WRITE ${corpus}/camera_aliases "${reader_4}a: &a [x, x, x]\nb: &b [*a, *a, *a]\nc: [*b, *b, *b]\nimage_width: 640\n")
  file(WRITE ${corpus}/calibration_aliases "${reader_5}${paper_rig}a0: &a0 [1, 1]\na1: &a1 [*a0, *a0]\n")
  add_test(NAME FileReaders.Fuzz
    COMMAND ${CMAKE_CURRENT_BINARY_DIR}/file_readers_fuzzer -runs=20000 -max_len=4096 -seed=1 ${corpus})
  set_tests_properties(FileReaders.Fuzz PROPERTIES LABELS slow ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1")
endif()

# The real firmware ELF on a simulated ATmega328P (libsimavr).
if(TARGET pantilt_fwsim)
  # Labelled slow: the firmware runs on the simulated AVR, where the sanitizers do not reach.
  pantilt_add_test(firmware_sim_test
    SOURCES firmware/firmware_sim_test.cpp
    LIBRARIES pantilt::fwsim pantilt::device LABELS slow)
  target_include_directories(firmware_sim_test PRIVATE ${PROJECT_SOURCE_DIR}/firmware/pantilt)
  target_compile_definitions(firmware_sim_test PRIVATE PT_FIRMWARE_ELF="${PANTILT_FIRMWARE_ELF}")
  add_dependencies(firmware_sim_test pantilt_firmware)
  if(PANTILT_BUILD_APPS)
    pantilt_add_test(pt_fwsim_test GLUE SOURCES apps/pt_fwsim_test.cpp)
    target_compile_definitions(pt_fwsim_test PRIVATE PT_FWSIM_PATH="$<TARGET_FILE:pt_fwsim>"
      PT_FIRMWARE_ELF="${PANTILT_FIRMWARE_ELF}")
    add_dependencies(pt_fwsim_test pt_fwsim pantilt_firmware)
    pantilt_add_test(pt_aim_device_test GLUE SOURCES apps/pt_aim_device_test.cpp LIBRARIES pantilt::device)
    target_compile_definitions(pt_aim_device_test PRIVATE PT_FWSIM_PATH="$<TARGET_FILE:pt_fwsim>"
      PT_AIM_PATH="$<TARGET_FILE:pt_aim>" PT_FIRMWARE_ELF="${PANTILT_FIRMWARE_ELF}"
      PANTILT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(pt_aim_device_test PRIVATE util)
    add_dependencies(pt_aim_device_test pt_fwsim pt_aim pantilt_firmware)
    pantilt_add_test(pt_aim_noisy_line_test GLUE SOURCES apps/pt_aim_noisy_line_test.cpp LABELS slow)
    target_compile_definitions(pt_aim_noisy_line_test PRIVATE PT_FWSIM_PATH="$<TARGET_FILE:pt_fwsim>"
      PT_AIM_PATH="$<TARGET_FILE:pt_aim>" PT_FIRMWARE_ELF="${PANTILT_FIRMWARE_ELF}")
    target_link_libraries(pt_aim_noisy_line_test PRIVATE util)
    add_dependencies(pt_aim_noisy_line_test pt_fwsim pt_aim pantilt_firmware)
    pantilt_add_test(pt_calibrate_live_test GLUE SOURCES apps/pt_calibrate_live_test.cpp
      LIBRARIES pantilt::io pantilt::sim LABELS slow)
    target_compile_definitions(pt_calibrate_live_test PRIVATE PT_FWSIM_PATH="$<TARGET_FILE:pt_fwsim>"
      PT_CALIBRATE_PATH="$<TARGET_FILE:pt_calibrate>" PT_CHECK_PATH="$<TARGET_FILE:pt_check>"
      PT_EVAL_PATH="$<TARGET_FILE:pt_eval>" PT_FIRMWARE_ELF="${PANTILT_FIRMWARE_ELF}")
    add_dependencies(pt_calibrate_live_test pt_fwsim pt_calibrate pt_check pt_eval pantilt_firmware)
    pantilt_add_test(pt_track_test GLUE SOURCES apps/pt_track_test.cpp LABELS slow)
    target_compile_definitions(pt_track_test PRIVATE PT_FWSIM_PATH="$<TARGET_FILE:pt_fwsim>" PT_SIM_PATH="$<TARGET_FILE:pt_sim>"
      PT_TRACK_PATH="$<TARGET_FILE:pt_track>" PT_FIRMWARE_ELF="${PANTILT_FIRMWARE_ELF}")
    add_dependencies(pt_track_test pt_fwsim pt_sim pt_track pantilt_firmware)
    # pt_view's window under a virtual X server, driven by xdotool (scripts/setup installs both).
    find_program(PANTILT_XVFB_RUN xvfb-run)
    find_program(PANTILT_XDOTOOL xdotool)
    if(PANTILT_XVFB_RUN AND PANTILT_XDOTOOL AND TARGET pt_view)
      add_test(NAME PtView.AClickOnABoardCornerPutsItOnTheChosenPixel
        COMMAND ${PANTILT_XVFB_RUN} -a -s "-screen 0 2200x1300x24"
                ${PANTILT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/apps/pt_view_test.py ${PROJECT_BINARY_DIR}/apps
                ${PANTILT_FIRMWARE_ELF})
      set_tests_properties(PtView.AClickOnABoardCornerPutsItOnTheChosenPixel PROPERTIES LABELS slow TIMEOUT 300)
      add_dependencies(pt_calibrate_live_test pt_view)
      if(TARGET pantilt_python)  # the same click through Python's pantilt.view and the tests' own hardware
        set_tests_properties(PtView.AClickOnABoardCornerPutsItOnTheChosenPixel PROPERTIES ENVIRONMENT
          "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/python/module;PYTHONDONTWRITEBYTECODE=1")
        add_dependencies(pt_calibrate_live_test pantilt_python)
      endif()
    endif()
  endif()
endif()
