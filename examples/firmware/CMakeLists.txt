# Example firmware: attitude integration with the generated rbm_so3 C code,
# run under QEMU with semihosting.  Configure with the toolchain file:
#   cmake -S examples/firmware -B build/fw \
#         -DCMAKE_TOOLCHAIN_FILE=$PWD/examples/firmware/arm-none-eabi.cmake [-DRBM_CPU=cortex-m0]
#   cmake --build build/fw
cmake_minimum_required(VERSION 3.13)

# This program only runs on the Arm target, so default to the toolchain file
# here (must come before project()).
if(NOT CMAKE_TOOLCHAIN_FILE)
  set(CMAKE_TOOLCHAIN_FILE ${CMAKE_CURRENT_SOURCE_DIR}/arm-none-eabi.cmake)
endif()
project(rbm_firmware_example LANGUAGES C)

# The generated code as the static library rbm::rbm: built here from
# generated/c, or, with -DRBM_FROM_PACKAGE=ON, the one `cmake --install`
# put under CMAKE_PREFIX_PATH (built with this toolchain file).
option(RBM_FROM_PACKAGE "Link the installed rbm package instead of building generated/c" OFF)
if(RBM_FROM_PACKAGE)
  find_package(rbm CONFIG REQUIRED)
else()
  add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../../generated/c rbm)
endif()

add_executable(attitude main.c startup.c)
set_target_properties(attitude PROPERTIES
  SUFFIX ".elf"
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/link.ld)
target_compile_options(attitude PRIVATE
  -Wall -Wextra -Wpedantic -Werror -Wconversion -Wdouble-promotion
  -Wshadow -Wcast-qual -Wstrict-prototypes)
target_link_libraries(attitude PRIVATE rbm::rbm m)
# newlib with semihosting (rdimon-crt0), our linker script, drop unused sections.
target_link_options(attitude PRIVATE
  --specs=rdimon.specs -T ${CMAKE_CURRENT_SOURCE_DIR}/link.ld -Wl,--gc-sections)

find_program(RBM_SIZE NAMES arm-none-eabi-size)
if(RBM_SIZE)
  add_custom_command(TARGET attitude POST_BUILD
    COMMAND ${RBM_SIZE} $<TARGET_FILE:attitude>
    VERBATIM)
endif()
