# SPDX-License-Identifier: Apache-2.0
# Bare-metal Cortex-M4F (STM32F4/G4 class: single-precision FPU, no double FPU), Debian's
# gcc-arm-none-eabi with newlib-nano. The images run in qemu-system-arm -M mps2-an386 (tests/mcu).
# The root CMakeLists.txt sees CMAKE_SYSTEM_NAME Generic and adds only the portable core and the
# MCU images; the spring table comes from a host-built generator (VSA_TABLE_GEN).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")

set(VSA_MCU_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(CMAKE_C_FLAGS_INIT "${VSA_MCU_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT
    "${VSA_MCU_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-exceptions -fno-rtti -fno-threadsafe-statics")
set(CMAKE_ASM_FLAGS_INIT "${VSA_MCU_CPU_FLAGS}")
# newlib-nano; semihosting (rdimon) gives printf and exit through the debugger/QEMU.
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${VSA_MCU_CPU_FLAGS} --specs=nano.specs --specs=rdimon.specs -Wl,--gc-sections")

# No executable can run here while CMake probes the compiler.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Eigen (header-only) is the host's: /usr/share/eigen3.
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
