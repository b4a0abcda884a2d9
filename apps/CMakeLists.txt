# The command-line tools. CLI11 is included by one file per tool (it costs ~4 s a file).
find_package(CLI11 REQUIRED)

add_library(pantilt_apps_common STATIC common/parse.cpp)
target_include_directories(pantilt_apps_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pantilt_apps_common PUBLIC pantilt::core pantilt::io)  # io: the number grammar

# The live tools' camera, rig and board (pt_calibrate --device, pt_check).
add_library(pantilt_apps_live STATIC common/live_rig.cpp)
target_include_directories(pantilt_apps_live PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pantilt_apps_live PUBLIC pantilt::capture pantilt::device pantilt::io)

add_executable(pt_aim pt_aim/main.cpp pt_aim/aim_command.cpp)
target_link_libraries(pt_aim PRIVATE pantilt::core pantilt::io pantilt::device pantilt_apps_common CLI11::CLI11)
install(TARGETS pt_aim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pt_sim pt_sim/main.cpp pt_sim/sim_command.cpp)
target_link_libraries(pt_sim PRIVATE pantilt::render pantilt_apps_common CLI11::CLI11)
install(TARGETS pt_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pt_calibrate pt_calibrate/main.cpp pt_calibrate/calibrate_command.cpp pt_calibrate/live_session.cpp)
target_link_libraries(pt_calibrate PRIVATE pantilt::pipeline pantilt::report pantilt::capture pantilt::device pantilt::io
                                           pantilt_apps_common pantilt_apps_live CLI11::CLI11)
install(TARGETS pt_calibrate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pt_eval pt_eval/main.cpp pt_eval/eval_command.cpp)
target_link_libraries(pt_eval PRIVATE pantilt::eval pantilt::io pantilt_apps_common CLI11::CLI11)
install(TARGETS pt_eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pt_check pt_check/main.cpp pt_check/check_command.cpp)
target_link_libraries(pt_check PRIVATE pantilt::eval pantilt_apps_common pantilt_apps_live CLI11::CLI11)
install(TARGETS pt_check RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(pt_track pt_track/main.cpp pt_track/track_command.cpp)
target_link_libraries(pt_track PRIVATE pantilt::capture pantilt::device pantilt::io pantilt_apps_common CLI11::CLI11)
install(TARGETS pt_track RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# pt_view alone needs OpenCV's highgui (a window: pantilt::view).
add_executable(pt_view pt_view/main.cpp pt_view/view_command.cpp)
target_link_libraries(pt_view PRIVATE pantilt::view pantilt_apps_common pantilt_apps_live CLI11::CLI11)
install(TARGETS pt_view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(TARGET pantilt_fwsim)
  add_executable(pt_fwsim pt_fwsim/main.cpp pt_fwsim/fwsim_command.cpp)
  target_link_libraries(pt_fwsim PRIVATE pantilt::fwsim pantilt::io pantilt_apps_common CLI11::CLI11)
  install(TARGETS pt_fwsim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The command lines (CLI11: ~4 s a file at -O2, the most of each tool's build) are glue.
pantilt_glue(SOURCES pt_aim/main.cpp pt_sim/main.cpp pt_calibrate/main.cpp pt_eval/main.cpp pt_check/main.cpp pt_track/main.cpp pt_view/main.cpp pt_fwsim/main.cpp)
