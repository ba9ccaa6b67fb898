# SPDX-License-Identifier: Apache-2.0
# vsa::mcu_runtime: the bare-metal runtime of the Cortex-M4F images (MCU builds only): vector table
# and reset (startup.cpp), the heap sealed after initialisation (heap_guard.cpp), SysTick as an
# instruction counter under QEMU (tick_counter.cpp), and the linker script for mps2-an386.
# An OBJECT library, so the vector table and _sbrk are always linked in.
add_library(vsa_mcu_runtime OBJECT src/startup.cpp src/heap_guard.cpp src/tick_counter.cpp)
add_library(vsa::mcu_runtime ALIAS vsa_mcu_runtime)
target_include_directories(vsa_mcu_runtime PUBLIC include)
target_link_libraries(vsa_mcu_runtime PRIVATE vsa::core_flags vsa::warnings)
set(VSA_MCU_LINKER_SCRIPT "${CMAKE_CURRENT_SOURCE_DIR}/mps2_an386.ld" CACHE INTERNAL "")
# --wrap=_malloc_r: heap_guard.cpp sees every allocation newlib makes.
target_link_options(vsa_mcu_runtime INTERFACE -nostartfiles "-T${VSA_MCU_LINKER_SCRIPT}" -Wl,--wrap=_malloc_r)

# vsa_add_mcu_image(NAME SOURCES ... LIBS ...): NAME.elf with the runtime, a map file, and its
# text / data / bss printed after each link (arm-none-eabi-size).
function(vsa_add_mcu_image name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${VSA_MCU_LINKER_SCRIPT}")
  target_link_libraries(${name} PRIVATE vsa::mcu_runtime ${ARG_LIBS} vsa::core_flags vsa::warnings)
  target_link_options(${name} PRIVATE "-Wl,-Map=$<TARGET_FILE_DIR:${name}>/${name}.map")
  add_custom_command(TARGET ${name} POST_BUILD COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${name}> VERBATIM)
endfunction()
