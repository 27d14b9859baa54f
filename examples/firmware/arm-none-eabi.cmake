# CMake toolchain file for arm-none-eabi-gcc (bare-metal Cortex-M, newlib).
#
#   cmake -S examples/firmware -B build/fw \
#         -DCMAKE_TOOLCHAIN_FILE=$PWD/examples/firmware/arm-none-eabi.cmake [-DRBM_CPU=cortex-m0]
#
# (Give an absolute path: CMake looks up a relative one in the build
# directory, then in the source directory examples/firmware.)
#
# RBM_CPU selects the core:
#   cortex-m4f (default)  -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
#   cortex-m0             -mcpu=cortex-m0 -mthumb -mfloat-abi=soft

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)

# Test-compile a static library: a bare-metal link needs startup code and a
# linker script, which CMake's compiler checks do not have.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(RBM_CPU "cortex-m4f" CACHE STRING "Target core: cortex-m4f or cortex-m0")
set_property(CACHE RBM_CPU PROPERTY STRINGS cortex-m4f cortex-m0)
# Make RBM_CPU visible inside CMake's try_compile projects too.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES RBM_CPU)

if(RBM_CPU STREQUAL "cortex-m4f")
  set(RBM_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
elseif(RBM_CPU STREQUAL "cortex-m0")
  set(RBM_CPU_FLAGS "-mcpu=cortex-m0 -mthumb -mfloat-abi=soft")
else()
  message(FATAL_ERROR "RBM_CPU must be cortex-m4f or cortex-m0, not '${RBM_CPU}'")
endif()

# -ffp-contract=off: no fused multiply-add, the same arithmetic as a host build
# with that flag (+ - * / sqrtf then agree bit for bit; libm sinf etc. may not).
set(CMAKE_C_FLAGS_INIT "${RBM_CPU_FLAGS} -Os -ffp-contract=off -ffunction-sections -fdata-sections")
set(CMAKE_ASM_FLAGS_INIT "${RBM_CPU_FLAGS}")
# (GCC links with CMAKE_C_FLAGS too, so the CPU flags also select the right multilib.)
