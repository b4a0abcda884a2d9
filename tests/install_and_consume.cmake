# Installs the built project into a fresh prefix and uses it as its users would:
#  - a CMake project linking everything: find_package(pantilt CONFIG REQUIRED) + pantilt::pantilt
#    (tests/consumer), built and run;
#  - a CMake project asking for COMPONENTS core only, configured with Ceres, OpenCV, yaml-cpp
#    and pkg-config hidden from CMake (tests/consumer_core), built and run;
#  - both programs again, built by the compiler alone with `pkg-config --cflags --libs` of
#    pantilt.pc and pantilt-core.pc;
#  - every installed header folder has its installed library, and every library its headers;
#  - the firmware ELF and HEX under share/pantilt/firmware, and the installed pt_fwsim finds it;
#  - `import pantilt` from the installed Python module (PYTHON_DIR, when built), and its type
#    stub beside it (pantilt-stubs).
cmake_minimum_required(VERSION 3.21)
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_VARIABLE output)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${what} failed (${result}):\n${output}")
  endif()
  message(STATUS "${what}: ok")
  set(step_output "${output}" PARENT_SCOPE)
endfunction()

run_step("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# CMake consumers.
run_step("configure full consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE} -B ${WORK_DIR}/full -G ${GENERATOR}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
  "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
# No stray messages from finding the dependencies (issue 30: Ceres said "Could NOT find METIS").
if(step_output MATCHES "Could NOT find")
  message(FATAL_ERROR "find_package(pantilt) printed a dependency's search:\n${step_output}")
endif()
run_step("build full consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/full)
run_step("run full consumer" ${WORK_DIR}/full/consumer ${WORK_DIR}/calib.yaml)
set(hidden "")
foreach(package Ceres OpenCV yaml-cpp PkgConfig)
  list(APPEND hidden -DCMAKE_DISABLE_FIND_PACKAGE_${package}=ON)
endforeach()
run_step("configure core consumer (Ceres, OpenCV, yaml-cpp, pkg-config hidden)" ${CMAKE_COMMAND}
  -S ${CORE_CONSUMER_SOURCE} -B ${WORK_DIR}/core -G ${GENERATOR} ${hidden}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
  "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}")
run_step("build core consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/core)
run_step("run core consumer" ${WORK_DIR}/core/consumer_core)
# Hidden from a consumer that needs it, a package must fail the configure, naming it.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE} -B ${WORK_DIR}/full-hidden -G ${GENERATOR}
  -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DCMAKE_PREFIX_PATH=${prefix}
  RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_VARIABLE output)
if(result EQUAL 0 OR NOT output MATCHES "pantilt component 'calib' needs Ceres 2.1, which was not found")
  message(FATAL_ERROR "a full consumer without Ceres configured or said something else (${result}):\n${output}")
endif()
message(STATUS "full consumer without Ceres: refused, naming it")

# pkg-config consumers: the compiler alone.
find_program(PKG_CONFIG pkg-config REQUIRED)
find_program(CXX NAMES c++ g++ REQUIRED)
file(GLOB pc_dir LIST_DIRECTORIES true ${prefix}/lib*/pkgconfig ${prefix}/lib/*/pkgconfig)
set(ENV{PKG_CONFIG_PATH} "${pc_dir}")
foreach(pc pantilt-core pantilt)
  run_step("pkg-config ${pc}" ${PKG_CONFIG} --cflags --libs ${pc})
  string(STRIP "${step_output}" flags)
  separate_arguments(flags UNIX_COMMAND "${flags}")
  if(pc STREQUAL "pantilt")
    run_step("build with pkg-config ${pc}" ${CXX} -std=c++17 ${CONSUMER_SOURCE}/main.cpp ${flags} -o ${WORK_DIR}/pc-full)
    run_step("run pkg-config ${pc} consumer" ${WORK_DIR}/pc-full ${WORK_DIR}/pc-calib.yaml)
  else()
    run_step("build with pkg-config ${pc}" ${CXX} -std=c++17 ${CORE_CONSUMER_SOURCE}/main.cpp ${flags} -o ${WORK_DIR}/pc-core)
    run_step("run pkg-config ${pc} consumer" ${WORK_DIR}/pc-core)
  endif()
endforeach()

# A .pc per installed library, each resolving (its pantilt libraries and packages found).
foreach(component core io sim vision render calib pipeline report device capture)
  if(NOT EXISTS ${pc_dir}/pantilt-${component}.pc)
    message(FATAL_ERROR "pantilt-${component}.pc is not installed in ${pc_dir}")
  endif()
  run_step("pkg-config pantilt-${component}" ${PKG_CONFIG} --print-errors --cflags --libs pantilt-${component})
endforeach()

# The README's example (it reads a calibration file) with pantilt-io alone, issue 30.
run_step("pkg-config pantilt-io" ${PKG_CONFIG} --cflags --libs pantilt-io)
string(STRIP "${step_output}" flags)
separate_arguments(flags UNIX_COMMAND "${flags}")
run_step("build the README's example with pkg-config pantilt-io" ${CXX} -std=c++17 ${EXAMPLE_SOURCE} ${flags}
         -o ${WORK_DIR}/pc-example)
run_step("run the README's example" ${WORK_DIR}/pc-example ${WORK_DIR}/pc-calib.yaml 0.4 -0.3 2.0)
if(NOT step_output MATCHES "pan [0-9.]+ us, tilt [0-9.]+ us")
  message(FATAL_ERROR "the README's example printed: ${step_output}")
endif()

# Installed headers and libraries match: include/pantilt/<module>/ and libpantilt_<module>.a.
file(GLOB header_dirs LIST_DIRECTORIES true RELATIVE ${prefix}/include/pantilt ${prefix}/include/pantilt/*)
file(GLOB_RECURSE libraries ${prefix}/lib*/libpantilt_*.a)
set(library_modules "")
foreach(library IN LISTS libraries)
  get_filename_component(name ${library} NAME_WE)
  string(REGEX REPLACE "^libpantilt_" "" module ${name})
  list(APPEND library_modules ${module})
endforeach()
foreach(dir IN LISTS header_dirs)
  if(IS_DIRECTORY ${prefix}/include/pantilt/${dir} AND NOT dir IN_LIST library_modules)
    message(FATAL_ERROR "include/pantilt/${dir}/ is installed but no libpantilt_${dir}.a (installed: ${library_modules})")
  endif()
endforeach()
foreach(module IN LISTS library_modules)
  if(NOT IS_DIRECTORY ${prefix}/include/pantilt/${module})
    message(FATAL_ERROR "libpantilt_${module}.a is installed without its headers include/pantilt/${module}/")
  endif()
endforeach()
message(STATUS "installed headers and libraries match: ${library_modules}")

# The firmware, and the installed pt_fwsim finding it (its --help names the firmware it found).
if(FIRMWARE)
  foreach(file pantilt.elf pantilt.hex)
    if(NOT EXISTS ${prefix}/share/pantilt/firmware/${file})
      message(FATAL_ERROR "share/pantilt/firmware/${file} is not installed")
    endif()
  endforeach()
  if(EXISTS ${prefix}/bin/pt_fwsim)
    run_step("pt_fwsim --help" ${prefix}/bin/pt_fwsim --help)
    string(FIND "${step_output}" "found: ${prefix}/share/pantilt/firmware/pantilt.elf" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "the installed pt_fwsim does not find the installed firmware:\n${step_output}")
    endif()
  endif()
  message(STATUS "firmware installed and found")
endif()

# The Python module.
if(PYTHON_DIR)
  set(ENV{PYTHONPATH} ${prefix}/${PYTHON_DIR})
  run_step("import pantilt" ${PYTHON} -c "import pantilt\nprint(pantilt.__file__, pantilt.__version__)")
  string(FIND "${step_output}" "${prefix}/${PYTHON_DIR}/pantilt" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "import pantilt found another module: ${step_output}")
  endif()
  if(NOT EXISTS ${prefix}/${PYTHON_DIR}/pantilt-stubs/__init__.pyi)
    message(FATAL_ERROR "the type stub is not installed as ${PYTHON_DIR}/pantilt-stubs/__init__.pyi")
  endif()
endif()
