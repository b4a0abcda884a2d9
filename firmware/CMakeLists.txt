# The firmware, cross-compiled with cmake/avr-gcc.cmake (the top level builds it as an external
# project when avr-gcc is present): the sketch in pantilt/ against the Arduino core sources
# that Debian's arduino-core-avr installs. Prints the flash and RAM use; `upload` flashes it.
cmake_minimum_required(VERSION 3.22)
project(pantilt_firmware C CXX ASM)

set(ARDUINO_AVR_DIR /usr/share/arduino/hardware/arduino/avr CACHE PATH "arduino-core-avr's hardware folder")
set(PANTILT_PORT /dev/ttyACM0 CACHE STRING "Serial port of the board, for the upload target")
set(MCU atmega328p)

set(mcu_flags -mmcu=${MCU} -DF_CPU=16000000L -DARDUINO=10819 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR)
set(CMAKE_C_FLAGS "" CACHE STRING "" FORCE)
set(CMAKE_CXX_FLAGS "" CACHE STRING "" FORCE)
add_compile_options(${mcu_flags} -Os -ffunction-sections -fdata-sections
                    $<$<COMPILE_LANGUAGE:CXX>:-std=gnu++11> $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions>
                    $<$<COMPILE_LANGUAGE:CXX>:-fno-threadsafe-statics>)
add_link_options(-mmcu=${MCU} -Wl,--gc-sections)

# The Arduino core (not ours: its own warnings are its own). gcc-avr 5.4 lacks DECIMAL_DIG.
file(GLOB core_sources ${ARDUINO_AVR_DIR}/cores/arduino/*.c ${ARDUINO_AVR_DIR}/cores/arduino/*.cpp
     ${ARDUINO_AVR_DIR}/cores/arduino/*.S)
add_library(arduino_core STATIC ${core_sources})
target_include_directories(arduino_core PUBLIC ${ARDUINO_AVR_DIR}/cores/arduino ${ARDUINO_AVR_DIR}/variants/standard)
target_compile_definitions(arduino_core PRIVATE DECIMAL_DIG=__DECIMAL_DIG__)

# The sketch: the .ino is C++ (the Arduino IDE builds the same folder).
set_source_files_properties(pantilt/pantilt.ino PROPERTIES LANGUAGE CXX)
add_executable(pantilt.elf pantilt/pantilt.ino pantilt/protocol.cpp)
set_target_properties(pantilt.elf PROPERTIES LINKER_LANGUAGE CXX)
target_compile_options(pantilt.elf PRIVATE -x c++ -Wall -Wextra -Werror)
target_link_libraries(pantilt.elf PRIVATE arduino_core)
add_custom_command(TARGET pantilt.elf POST_BUILD
  COMMAND avr-objcopy -O ihex -R .eeprom $<TARGET_FILE:pantilt.elf> pantilt.hex
  COMMAND avr-size --format=avr --mcu=${MCU} $<TARGET_FILE:pantilt.elf>
  COMMENT "pantilt firmware: flash and RAM use")

add_custom_target(upload
  COMMAND avrdude -p m328p -c arduino -P ${PANTILT_PORT} -b 115200 -D -U flash:w:pantilt.hex:i
  DEPENDS pantilt.elf
  COMMENT "Flashing pantilt.hex to ${PANTILT_PORT} (cmake -DPANTILT_PORT=...)")
