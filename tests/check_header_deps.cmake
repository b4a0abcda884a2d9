# The public headers agree with the targets: a header under include/pantilt/<module>/ belongs
# to the target pantilt_<module> and may include only headers of that module, of the targets
# among its public (transitive) dependencies, of the standard library and of the third-party
# packages those targets make public. RULES is the file tests/CMakeLists.txt writes at
# configure time from the real targets: for each module, allowed_<module> lists the pantilt
# modules and the third-party include prefixes it may use.
#   cmake -DRULES=<file> -DINCLUDE_DIR=<repo>/include -P check_header_deps.cmake
cmake_minimum_required(VERSION 3.21)
include(${RULES})

# Third-party include prefixes a header may name only when a dependency makes them public.
set(third_party opencv2 ceres yaml-cpp libserial simavr OpenNI.h gtest benchmark CLI)

file(GLOB_RECURSE headers RELATIVE ${INCLUDE_DIR}/pantilt ${INCLUDE_DIR}/pantilt/*.hpp)
set(problems "")
foreach(header IN LISTS headers)
  if(header MATCHES "^([^/]+)/")
    set(module ${CMAKE_MATCH_1})
  elseif(header STREQUAL "core.hpp")
    set(module core)
  else()
    set(module pantilt)  # pantilt.hpp: the umbrella target, everything
  endif()
  if(NOT DEFINED allowed_${module})
    string(APPEND problems "  pantilt/${header}: no target pantilt_${module} compiles it\n")
    continue()
  endif()
  file(STRINGS ${INCLUDE_DIR}/pantilt/${header} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line IN LISTS lines)
    if(NOT line MATCHES "#[ \t]*include[ \t]*[<\"]([^>\"]+)[>\"]")
      continue()
    endif()
    set(included ${CMAKE_MATCH_1})
    if(included MATCHES "^pantilt/([^/.]+)/")
      set(needed ${CMAKE_MATCH_1})
    elseif(included MATCHES "^pantilt/(version|core)\\.hpp$")
      set(needed core)
    elseif(included MATCHES "^pantilt/pantilt\\.hpp$")
      set(needed pantilt)
    else()
      set(needed "")
      foreach(prefix IN LISTS third_party)
        if(included MATCHES "^${prefix}")
          set(needed ${prefix})
        endif()
      endforeach()
      if(needed STREQUAL "")
        continue()  # the standard library, Eigen (core's), the system
      endif()
    endif()
    if(NOT needed IN_LIST allowed_${module})
      string(APPEND problems "  pantilt/${header} includes <${included}>, but pantilt_${module}'s public dependencies are: ${allowed_${module}}\n")
    endif()
  endforeach()
endforeach()
if(problems)
  message(FATAL_ERROR "public headers that include what their target does not provide:\n${problems}")
endif()
list(LENGTH headers count)
message(STATUS "${count} public headers include only what their targets provide")
