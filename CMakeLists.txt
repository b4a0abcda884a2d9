# pantilt: calibrate and aim home-built pan-tilt camera rigs.
# Targets, one per folder of include/pantilt/ (docs/architecture.md has the layers): core
# (kinematics and aiming, Eigen only), io (file formats, yaml-cpp), sim (synthetic rigs), vision
# and render (OpenCV), calib (Ceres), pipeline (dataset to calibration), report, device
# (libserial), capture (live sessions); eval and fwsim (not installed: pt_eval and pt_fwsim's);
# and the umbrella pantilt::pantilt.
cmake_minimum_required(VERSION 3.21)
project(pantilt VERSION 0.1.0 DESCRIPTION "Calibrate and aim home-built pan-tilt camera rigs" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(PANTILT_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(PANTILT_BUILD_APPS "Build pt_aim and the other tools" ON)
option(PANTILT_BUILD_BENCH "Build the benchmarks in bench/" ${PROJECT_IS_TOP_LEVEL})
option(PANTILT_BUILD_EXAMPLES "Build the examples in examples/" ${PROJECT_IS_TOP_LEVEL})
# Glue (the tools' command lines, the Python bindings, the tests that drive the tools or parse
# files) does no numeric work: in test builds it compiles at -O0, a third faster, while the
# library and the tests that solve problems stay optimised. Release builds optimise it all.
option(PANTILT_GLUE_O0 "Compile the command-line, binding and tool-driving test glue at -O0" ${PANTILT_BUILD_TESTS})
function(pantilt_glue)
  cmake_parse_arguments(ARG "" "" "TARGETS;SOURCES" ${ARGN})
  if(PANTILT_GLUE_O0)
    foreach(target IN LISTS ARG_TARGETS)
      target_compile_options(${target} PRIVATE -O0)
    endforeach()
    if(ARG_SOURCES)
      set_source_files_properties(${ARG_SOURCES} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} PROPERTIES COMPILE_OPTIONS -O0)
    endif()
  endif()
endfunction()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/pantilt/version.hpp @ONLY)

# --- pantilt::core: kinematics and aiming, Eigen only --------------------------------------
add_library(pantilt_core src/core/aim.cpp src/core/pointing_error.cpp src/core/projection_uncertainty.cpp)
add_library(pantilt::core ALIAS pantilt_core)
set_target_properties(pantilt_core PROPERTIES EXPORT_NAME core OUTPUT_NAME pantilt_core)
target_include_directories(pantilt_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pantilt_core PUBLIC Eigen3::Eigen)
target_compile_features(pantilt_core PUBLIC cxx_std_17)

# --- pantilt::io: the calibration file, the dataset, truth.yaml and URDF, yaml-cpp -----------
add_library(pantilt_io
  src/io/atomic_file.cpp
  src/io/calibration_file.cpp
  src/io/camera_file.cpp
  src/io/csv_reader.cpp
  src/io/dataset.cpp
  src/io/image_info.cpp
  src/io/truth_file.cpp
  src/io/urdf.cpp
  src/io/yaml_reader.cpp)
add_library(pantilt::io ALIAS pantilt_io)
set_target_properties(pantilt_io PROPERTIES EXPORT_NAME io OUTPUT_NAME pantilt_io)
target_link_libraries(pantilt_io PUBLIC pantilt_core PRIVATE yaml-cpp)

# --- pantilt::sim: synthetic rigs with known truth and their observations, Eigen only -------
add_library(pantilt_sim src/sim/presets.cpp src/sim/stations.cpp src/sim/servo.cpp src/sim/observe.cpp)
add_library(pantilt::sim ALIAS pantilt_sim)
set_target_properties(pantilt_sim PROPERTIES EXPORT_NAME sim OUTPUT_NAME pantilt_sim)
target_link_libraries(pantilt_sim PUBLIC pantilt_core)

# --- pantilt::vision: checkerboard corners in images, in 3D from depth or PnP, OpenCV --------
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
add_library(pantilt_vision src/vision/blob.cpp src/vision/board_detection.cpp src/vision/corner_order.cpp src/vision/corners_3d.cpp
                           src/vision/dataset_corners.cpp)
add_library(pantilt::vision ALIAS pantilt_vision)
set_target_properties(pantilt_vision PROPERTIES EXPORT_NAME vision OUTPUT_NAME pantilt_vision)
target_link_libraries(pantilt_vision PUBLIC pantilt_core pantilt_io ${OpenCV_LIBS})

# --- pantilt::render: the synthetic rig's images, measured corners and datasets on disk, OpenCV --
add_library(pantilt_render src/render/render.cpp src/render/measured_corners.cpp src/render/write_dataset.cpp src/render/truth.cpp)
add_library(pantilt::render ALIAS pantilt_render)
set_target_properties(pantilt_render PROPERTIES EXPORT_NAME render OUTPUT_NAME pantilt_render)
target_link_libraries(pantilt_render PUBLIC pantilt_sim pantilt_io pantilt_vision ${OpenCV_LIBS})

# --- pantilt::calib: the axis and servo calibration, Ceres -----------------------------------
find_package(Ceres 2.1 REQUIRED)
add_library(pantilt_calib
  src/calib/calibrate.cpp src/calib/bundle_fit.cpp src/calib/covariance.cpp src/calib/culprit.cpp src/calib/diagnostics.cpp src/calib/fit_problem.cpp
  src/calib/fit_statistics.cpp src/calib/held_quantities.cpp src/calib/joint.cpp src/calib/linear.cpp src/calib/moves.cpp src/calib/noise_components.cpp
  src/calib/noise_learning.cpp src/calib/pixel_residual.cpp src/calib/rigid_fit.cpp src/calib/servo_map_fit.cpp
  src/calib/validate.cpp src/calib/whitening.cpp)
add_library(pantilt::calib ALIAS pantilt_calib)
set_target_properties(pantilt_calib PROPERTIES EXPORT_NAME calib OUTPUT_NAME pantilt_calib)
target_link_libraries(pantilt_calib PUBLIC pantilt_core PRIVATE Ceres::ceres)

# --- pantilt::pipeline: a dataset (or a simulated sweep) to the calibrator's input and on to a
# calibration, the one way pt_calibrate, pt_eval and the live session go -----------------------
add_library(pantilt_pipeline src/pipeline/calibration_input.cpp src/pipeline/calibrate_dataset.cpp src/pipeline/diagnostics.cpp
            src/pipeline/placement_forecast.cpp)
add_library(pantilt::pipeline ALIAS pantilt_pipeline)
set_target_properties(pantilt_pipeline PROPERTIES EXPORT_NAME pipeline OUTPUT_NAME pantilt_pipeline)
target_link_libraries(pantilt_pipeline PUBLIC pantilt_calib pantilt_io pantilt_sim pantilt_vision PRIVATE pantilt_render)

# --- pantilt::report: the calibration's summary and report picture, OpenCV --------------------
add_library(pantilt_report src/report/calibration_report.cpp src/report/calibration_summary.cpp src/report/dataset_report.cpp)
add_library(pantilt::report ALIAS pantilt_report)
set_target_properties(pantilt_report PROPERTIES EXPORT_NAME report OUTPUT_NAME pantilt_report)
target_link_libraries(pantilt_report PUBLIC pantilt_core pantilt_calib pantilt_pipeline ${OpenCV_LIBS} PRIVATE pantilt_io)

# --- pantilt::device: the serial link to the firmware, libserial (pkg-config only) ------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIAL REQUIRED IMPORTED_TARGET libserial)
# The firmware's protocol code (plain C++) is compiled in: one CRC-8 and one grammar for both
# ends of the line.
add_library(pantilt_device src/device/servo_link.cpp src/device/approach.cpp firmware/pantilt/protocol.cpp)
add_library(pantilt::device ALIAS pantilt_device)
set_target_properties(pantilt_device PROPERTIES EXPORT_NAME device OUTPUT_NAME pantilt_device)
target_include_directories(pantilt_device PRIVATE ${PROJECT_SOURCE_DIR}/firmware/pantilt)
target_link_libraries(pantilt_device PUBLIC pantilt_core PRIVATE PkgConfig::LIBSERIAL)

# --- pantilt::capture: live calibration sessions (cameras, the sweep), OpenCV -----------------
pkg_check_modules(OPENNI2 IMPORTED_TARGET libopenni2)
add_library(pantilt_capture src/capture/camera.cpp src/capture/sim_camera.cpp src/capture/openni2_camera.cpp
                            src/capture/session.cpp src/capture/closed_loop.cpp
                            src/capture/tracking.cpp src/capture/sim_tracking.cpp src/capture/targets.cpp)
add_library(pantilt::capture ALIAS pantilt_capture)
set_target_properties(pantilt_capture PROPERTIES EXPORT_NAME capture OUTPUT_NAME pantilt_capture)
target_include_directories(pantilt_capture PRIVATE ${PROJECT_SOURCE_DIR}/src)
# sim is public for sim_camera.hpp (the synthetic rig as a camera).
target_link_libraries(pantilt_capture PUBLIC pantilt_core pantilt_io pantilt_sim pantilt_device ${OpenCV_LIBS}
                                      PRIVATE pantilt_render pantilt_vision)
# Faces as tracking targets: OpenCV's objdetect (its Haar cascades: Debian's opencv-data).
target_link_libraries(pantilt_capture PRIVATE opencv_objdetect)
# ArUco markers as tracking targets: OpenCV's aruco module (Debian's libopencv-dev brings
# libopencv-contrib-dev), when it is there.
if(TARGET opencv_aruco)
  target_compile_definitions(pantilt_capture PRIVATE PANTILT_HAVE_ARUCO)
  target_link_libraries(pantilt_capture PRIVATE opencv_aruco)
endif()
set(PANTILT_HAVE_OPENNI2 FALSE)  # for pantiltConfig.cmake
if(OPENNI2_FOUND)
  set(PANTILT_HAVE_OPENNI2 TRUE)
  target_compile_definitions(pantilt_capture PRIVATE PANTILT_HAVE_OPENNI2)
  target_link_libraries(pantilt_capture PRIVATE PkgConfig::OPENNI2)
endif()

# --- pantilt::eval: the paper's targeting experiment on the synthetic rig (pt_eval) and on a live one (pt_check), not installed --
add_library(pantilt_eval STATIC src/eval/targeting.cpp src/eval/chart.cpp src/eval/check.cpp)
add_library(pantilt::eval ALIAS pantilt_eval)
target_link_libraries(pantilt_eval PUBLIC pantilt_sim pantilt_calib pantilt_capture pantilt_device pantilt_io ${OpenCV_LIBS}
                                    PRIVATE pantilt_pipeline pantilt_render pantilt_vision)

# --- pantilt::view: click to aim (pt_view, Python's pantilt.view), OpenCV's highgui, not installed --
# (OpenCV's package imports every module's target; OpenCV_LIBS stays the libraries' five.)
if(NOT TARGET opencv_highgui)
  message(FATAL_ERROR "pantilt: OpenCV's highgui module is missing (libopencv-highgui-dev)")
endif()
add_library(pantilt_view STATIC src/view/view.cpp)
add_library(pantilt::view ALIAS pantilt_view)
target_link_libraries(pantilt_view PUBLIC pantilt_capture pantilt_device pantilt_io opencv_highgui PRIVATE pantilt_vision)

# --- pantilt::pantilt: everything ----------------------------------------------------------
add_library(pantilt_pantilt INTERFACE)
add_library(pantilt::pantilt ALIAS pantilt_pantilt)
set_target_properties(pantilt_pantilt PROPERTIES EXPORT_NAME pantilt)
target_link_libraries(pantilt_pantilt INTERFACE pantilt_core pantilt_io pantilt_sim pantilt_render pantilt_vision pantilt_calib pantilt_pipeline pantilt_report pantilt_device pantilt_capture)

# --- the firmware: cross-compiled with avr-gcc when it is present (firmware/CMakeLists.txt) ----
find_program(PANTILT_AVR_GCC avr-gcc)
set(firmware_default OFF)
if(PANTILT_AVR_GCC AND EXISTS /usr/share/arduino/hardware/arduino/avr/cores/arduino)
  set(firmware_default ON)
endif()
option(PANTILT_BUILD_FIRMWARE "Build the Arduino firmware (needs gcc-avr, avr-libc, arduino-core-avr)"
       ${firmware_default})
if(PANTILT_BUILD_FIRMWARE)
  include(ExternalProject)
  set(PANTILT_PORT /dev/ttyACM0 CACHE STRING "Serial port of the board, for the upload target")
  ExternalProject_Add(pantilt_firmware
    SOURCE_DIR ${PROJECT_SOURCE_DIR}/firmware
    BINARY_DIR ${PROJECT_BINARY_DIR}/firmware
    CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/cmake/avr-gcc.cmake -DCMAKE_BUILD_TYPE=MinSizeRel
               -DPANTILT_PORT=${PANTILT_PORT}
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    BUILD_BYPRODUCTS ${PROJECT_BINARY_DIR}/firmware/pantilt.elf ${PROJECT_BINARY_DIR}/firmware/pantilt.hex)
  set(PANTILT_FIRMWARE_ELF ${PROJECT_BINARY_DIR}/firmware/pantilt.elf)
  # Installed so that a user of the package can flash (firmware/README.md has the avrdude line)
  # and run pt_fwsim, which looks here (../share/pantilt/firmware from its own folder) first.
  install(FILES ${PROJECT_BINARY_DIR}/firmware/pantilt.elf ${PROJECT_BINARY_DIR}/firmware/pantilt.hex
    DESTINATION ${CMAKE_INSTALL_DATADIR}/pantilt/firmware)
  # pantilt::fwsim: the firmware ELF on a simulated board (libsimavr), for pt_fwsim and tests.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(SIMAVR IMPORTED_TARGET simavr)
  if(SIMAVR_FOUND)
    add_library(pantilt_fwsim STATIC src/fwsim/sim_board.cpp)
    add_library(pantilt::fwsim ALIAS pantilt_fwsim)
    target_include_directories(pantilt_fwsim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
    target_link_libraries(pantilt_fwsim PUBLIC PkgConfig::SIMAVR elf)
  endif()
  add_custom_target(upload
    COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR}/firmware --target upload
    DEPENDS pantilt_firmware
    USES_TERMINAL
    COMMENT "Flashing the firmware to ${PANTILT_PORT} (configure with -DPANTILT_PORT=...)")
endif()

if(PANTILT_BUILD_APPS)
  add_subdirectory(apps)
endif()

# Debian's python3, for which scripts/setup installs python3-dev, numpy, pytest, OpenCV's and
# PyYAML's modules (another python3 first on PATH may lack them): the Python module is built for
# it and the Python tests run with it.
find_program(PANTILT_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PANTILT_PYTHON3)
  find_program(PANTILT_PYTHON3 python3)
endif()
option(PANTILT_BUILD_PYTHON "Build the Python module (needs pybind11-dev and python3-dev)" ON)
if(PANTILT_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(PANTILT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(PANTILT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(PANTILT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# --- install and the exported package ------------------------------------------------------
# One export set per library, so find_package(pantilt COMPONENTS core) loads pantilt::core and
# finds Eigen alone (cmake/pantiltConfig.cmake.in); the components and what each needs of the
# others come from the targets themselves. The umbrella pantilt::pantilt comes with no
# components (everything).
set(PANTILT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pantilt)
set(pantilt_components core io sim vision render calib pipeline report device capture)  # dependency order
set(PANTILT_COMPONENT_REQUIRES "")
foreach(component IN LISTS pantilt_components)
  install(TARGETS pantilt_${component} EXPORT pantilt_${component}Targets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(EXPORT pantilt_${component}Targets NAMESPACE pantilt:: DESTINATION ${PANTILT_CMAKE_DIR})
  # Each installed library's headers: include/pantilt/<component>/ belongs to pantilt_<component>
  # (eval and fwsim, which are not installed, keep theirs).
  install(DIRECTORY include/pantilt/${component} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pantilt)
  get_target_property(links pantilt_${component} LINK_LIBRARIES)
  set(requires "")
  foreach(link IN LISTS links)
    if(link MATCHES "^pantilt_(.+)$" AND CMAKE_MATCH_1 IN_LIST pantilt_components)
      list(APPEND requires ${CMAKE_MATCH_1})
    endif()
  endforeach()
  string(APPEND PANTILT_COMPONENT_REQUIRES "set(_pantilt_requires_${component} \"${requires}\")\n")
endforeach()
install(TARGETS pantilt_pantilt EXPORT pantilt_pantiltTargets)
install(EXPORT pantilt_pantiltTargets NAMESPACE pantilt:: DESTINATION ${PANTILT_CMAKE_DIR})
install(FILES include/pantilt/core.hpp include/pantilt/pantilt.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pantilt)
install(FILES ${PROJECT_BINARY_DIR}/include/pantilt/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pantilt)
configure_package_config_file(cmake/pantiltConfig.cmake.in ${PROJECT_BINARY_DIR}/pantiltConfig.cmake
  INSTALL_DESTINATION ${PANTILT_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/pantiltConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/pantiltConfig.cmake ${PROJECT_BINARY_DIR}/pantiltConfigVersion.cmake
  DESTINATION ${PANTILT_CMAKE_DIR})

# pkg-config, for Makefile and Meson users: pantilt-<component> for each library (pantilt-core:
# Eigen only; pantilt-io: the core and pantilt's files, reading a calibration to aim with it)
# and pantilt (everything).
# The libraries are static, so pantilt.pc names every dependency; Ceres has no .pc file and is
# linked as -lceres (Debian's libceres-dev ships the shared library too).
set(PANTILT_PC_REQUIRES "eigen3 yaml-cpp opencv4 libserial")
if(PANTILT_HAVE_OPENNI2)
  string(APPEND PANTILT_PC_REQUIRES " libopenni2")
endif()
set(PANTILT_PC_LIBS "")
list(REVERSE pantilt_components)
foreach(component IN LISTS pantilt_components)
  string(APPEND PANTILT_PC_LIBS " -lpantilt_${component}")
endforeach()
list(REVERSE pantilt_components)
# The prefix is found from the .pc file's own place, so `cmake --install --prefix` anywhere works.
string(REGEX REPLACE "[^/]+" ".." PANTILT_PC_UP "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
configure_file(cmake/pantilt.pc.in ${PROJECT_BINARY_DIR}/pantilt.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/pantilt.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
# pantilt-<component>.pc, one per installed library, from what its target links (static
# libraries: the private links too): the pantilt libraries as pantilt-<component>, the packages
# by their .pc names, Ceres (no .pc) as -lceres.
set(pc_description_core "the kinematics and aiming (Eigen only)")
set(pc_description_io "the kinematics, aiming and pantilt's files (Eigen, yaml-cpp)")
set(pc_description_sim "synthetic rigs and their observations")
set(pc_description_vision "the checkerboard's corners in images (OpenCV)")
set(pc_description_render "the synthetic rig's images and datasets (OpenCV)")
set(pc_description_calib "the axis and servo calibration (Ceres)")
set(pc_description_pipeline "a dataset to a calibration")
set(pc_description_report "the calibration's summary and report picture (OpenCV)")
set(pc_description_device "the serial link to the firmware (libserial)")
set(pc_description_capture "live calibration sessions (cameras, the sweep)")
foreach(component IN LISTS pantilt_components)
  get_target_property(links pantilt_${component} LINK_LIBRARIES)
  set(PC_COMPONENT ${component})
  set(PC_DESCRIPTION "${pc_description_${component}}")
  set(requires "")
  set(PC_EXTRA_LIBS "")
  foreach(link IN LISTS links)
    if(link MATCHES "^pantilt_(.+)$" AND CMAKE_MATCH_1 IN_LIST pantilt_components)
      list(APPEND requires pantilt-${CMAKE_MATCH_1})
    elseif(link STREQUAL "Eigen3::Eigen")
      list(APPEND requires eigen3)
    elseif(link STREQUAL "yaml-cpp" OR link STREQUAL "yaml-cpp::yaml-cpp")
      list(APPEND requires yaml-cpp)
    elseif(link MATCHES "^opencv_")
      list(APPEND requires opencv4)
    elseif(link STREQUAL "PkgConfig::LIBSERIAL")
      list(APPEND requires libserial)
    elseif(link STREQUAL "PkgConfig::OPENNI2")
      list(APPEND requires libopenni2)
    elseif(link STREQUAL "Ceres::ceres")
      string(APPEND PC_EXTRA_LIBS " -lceres")
    else()
      message(FATAL_ERROR "pantilt-${component}.pc: no pkg-config name for ${link} (CMakeLists.txt)")
    endif()
  endforeach()
  list(REMOVE_DUPLICATES requires)
  list(JOIN requires " " PC_REQUIRES)
  configure_file(cmake/pantilt-component.pc.in ${PROJECT_BINARY_DIR}/pantilt-${component}.pc @ONLY)
  install(FILES ${PROJECT_BINARY_DIR}/pantilt-${component}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endforeach()

# The documentation and the rig.yaml templates, for a user of the installed tools.
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md" PATTERN "*.png")
install(DIRECTORY examples/rigs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pantilt/rigs)

# --- the Debian package: `cpack` in a build directory (docs/building.md) ----------------------
# One package, pantilt_<version>_<arch>.deb, of everything `cmake --install` puts in place, under
# /usr: the tools on the PATH, the libraries, headers, CMake and pkg-config files, the Python
# module (and its stub) where Debian's python3 finds it, the firmware. apt install ./pantilt_*.deb
# installs it with what it needs (dpkg-shlibdeps reads the tools' and the module's libraries);
# the -dev packages that building against it needs are recommended; apt remove takes it all away.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME pantilt)
set(CPACK_PACKAGE_VENDOR "pantilt")
set(CPACK_PACKAGE_CONTACT "pantilt developers <pantilt@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_DESCRIPTION "Calibrates both axes of a home-built pan-tilt rig in 3D and its servos' \
pulse-to-angle maps from a checkerboard sweep, and solves the inverse kinematics that puts any 3D target on \
any pixel: the tools pt_calibrate, pt_aim, pt_sim, pt_eval and pt_fwsim, the C++ libraries (CMake and \
pkg-config), the Python module and the Arduino firmware.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)  # xz takes minutes over the static libraries, for little
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${PANTILT_PYTHON_DEPENDS}")  # with the module: its interpreter, numpy
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libeigen3-dev, libyaml-cpp-dev, libopencv-dev, libceres-dev, libserial-dev, pkg-config")
include(CPack)
