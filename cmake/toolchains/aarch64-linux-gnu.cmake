# SPDX-License-Identifier: Apache-2.0
# The aarch64 Linux board (Debian 12 arm64: Raspberry Pi 4/5, CM4-class controllers), cross-built
# on an x86-64 Debian 12 host (preset board-aarch64; host_tools/vsa build --board aarch64).
#
#   compiler   Debian's aarch64-linux-gnu-g++ (g++-aarch64-linux-gnu): it brings its own libc and
#              libstdc++ headers and startup files (libc6-dev-arm64-cross, libstdc++-12-dev-arm64-cross)
#   sysroot    VSA_ARM64_SYSROOT (default ${XDG_CACHE_HOME:-$HOME/.cache}/vsa-sysroot/arm64), made by
#              host_tools/cross/sysroot-arm64: root/ holds the Debian arm64 packages (yaml-cpp,
#              Eigen, GoogleTest, GLib, ...), lcm/ the PyPI lcm wheel for manylinux_2_28_aarch64
#   emulator   qemu-aarch64-static -L <root>: ctest and gtest_discover_tests run the aarch64
#              programs on the host with no binfmt registration
#
# Host programs the build runs are passed in, never built for the target: VSA_TABLE_GEN (the spring
# table generator) and VSA_HOST_LCM_GEN (lcm-gen; cmake/VsaLcm.cmake points the wheel's imported
# lcm-gen at it).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# No fused multiply-add contraction: GCC contracts a*b+c into one FMA by default where the ISA has
# one (aarch64 does; x86-64 without -mfma does not), which changes the last bits of doubles. Seen:
# the spring table built at run time on aarch64 differed from the one the host generated
# (SpringTableTest.GeneratedTableEqualsOneBuiltAtRunTime); with contraction off the board computes
# the host's doubles bit for bit, so what the host tiers verify is what the board runs.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off")

# try_compile projects read this file again: hand them the sysroot's directory.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES VSA_ARM64_SYSROOT)
if(NOT VSA_ARM64_SYSROOT)
  if(DEFINED ENV{VSA_ARM64_SYSROOT})
    set(VSA_ARM64_SYSROOT "$ENV{VSA_ARM64_SYSROOT}")
  elseif(DEFINED ENV{XDG_CACHE_HOME} AND NOT "$ENV{XDG_CACHE_HOME}" STREQUAL "")
    set(VSA_ARM64_SYSROOT "$ENV{XDG_CACHE_HOME}/vsa-sysroot/arm64")
  else()
    set(VSA_ARM64_SYSROOT "$ENV{HOME}/.cache/vsa-sysroot/arm64")
  endif()
endif()
set(VSA_ARM64_SYSROOT "${VSA_ARM64_SYSROOT}" CACHE PATH
    "The board sysroot made by host_tools/cross/sysroot-arm64 (root/ and lcm/)")
if(NOT EXISTS "${VSA_ARM64_SYSROOT}/root/usr/lib/aarch64-linux-gnu" OR
   NOT EXISTS "${VSA_ARM64_SYSROOT}/lcm/lib/lcm/cmake/lcmConfig.cmake")
  message(FATAL_ERROR "aarch64 toolchain: no sysroot at ${VSA_ARM64_SYSROOT}: make it with "
                      "host_tools/cross/sysroot-arm64 (or host_tools/vsa build --board aarch64)")
endif()

set(CMAKE_SYSROOT "${VSA_ARM64_SYSROOT}/root")
# Libraries, headers and CMake packages from the sysroot and the wheel only; programs from the host.
set(CMAKE_FIND_ROOT_PATH "${VSA_ARM64_SYSROOT}/lcm")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(lcm_DIR "${VSA_ARM64_SYSROOT}/lcm/lib/lcm/cmake" CACHE PATH "The aarch64 lcm wheel's CMake package")

# qemu-user opens the program's absolute paths (the loader /lib/ld-linux-aarch64.so.1, the
# libraries in /usr/lib/aarch64-linux-gnu) under -L first, so the sysroot's loader finds the
# sysroot's libc, libstdc++, yaml-cpp and GLib by its default search; liblcm is found by the
# build tree's RPATH (the wheel's lib/, outside the sysroot, so qemu falls back to the host path).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L "${CMAKE_SYSROOT}")
