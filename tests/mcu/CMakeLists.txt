# SPDX-License-Identifier: Apache-2.0
# The Cortex-M4F tier (label cross). Two halves:
#   host build: vsa_mcu_session_gen, which runs a closed-loop session (controller + plant, one
#               process) and writes it out as C++ for the target;
#   MCU build (VSA_TARGET_MCU): the images, run under qemu-system-arm -M mps2-an386 by ctest:
#     vsa_mcu_session     replays that session on the target and compares commands; the figures
#     vsa_mcu_core        the core alone (the footprint)
#     vsa_mcu_heap_guard  a malloc after initialisation must fail loudly
if(NOT VSA_TARGET_MCU)
  find_package(CLI11 CONFIG REQUIRED)
  add_executable(vsa_mcu_session_gen session_gen.cpp)
  target_link_libraries(vsa_mcu_session_gen PRIVATE vsa::control vsa::spring_table_data vsa::plant
                        vsa::plant_hal_link vsa::config_yaml CLI11::CLI11 vsa::warnings)
  target_include_directories(vsa_mcu_session_gen PRIVATE ${PROJECT_SOURCE_DIR}/tests/closed_loop)
  return()
endif()

set(VSA_MCU_SESSION_GEN "" CACHE FILEPATH "A host-built vsa_mcu_session_gen (tests/mcu)")
if(NOT VSA_MCU_SESSION_GEN)
  message(FATAL_ERROR "VSA_MCU_SESSION_GEN: give a host-built vsa_mcu_session_gen (the preset "
                      "mcu-cortex-m4f takes the host-release tree's; host_tools/vsa build --mcu builds it)")
endif()
set(_gen "${CMAKE_CURRENT_BINARY_DIR}/generated")
add_custom_command(
  OUTPUT "${_gen}/session_config.cpp" "${_gen}/session_data.cpp"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${_gen}"
  COMMAND "${VSA_MCU_SESSION_GEN}" --config "${VSA_ACTUATOR_CONFIG}" --out-config "${_gen}/session_config.cpp"
          --out-session "${_gen}/session_data.cpp"
  DEPENDS "${VSA_ACTUATOR_CONFIG}" "${VSA_MCU_SESSION_GEN}"
  COMMENT "Running the host closed-loop session for the Cortex-M4F harness"
  VERBATIM)

vsa_add_mcu_image(vsa_mcu_session SOURCES mcu_session_main.cpp "${_gen}/session_config.cpp" "${_gen}/session_data.cpp"
                  LIBS vsa::control vsa::spring_table_data)
vsa_add_mcu_image(vsa_mcu_core SOURCES mcu_core_main.cpp "${_gen}/session_config.cpp"
                  LIBS vsa::control vsa::spring_table_data)
vsa_add_mcu_image(vsa_mcu_heap_guard SOURCES heap_guard_main.cpp)
foreach(image vsa_mcu_session vsa_mcu_core)
  target_include_directories(${image} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
endforeach()

find_program(VSA_QEMU_SYSTEM_ARM qemu-system-arm REQUIRED)
function(vsa_add_qemu_test name image exit_status output)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} "-DQEMU=${VSA_QEMU_SYSTEM_ARM}" "-DIMAGE=$<TARGET_FILE:${image}>"
                   "-DEXPECT_EXIT=${exit_status}" "-DEXPECT_OUTPUT=${output}"
                   -P "${CMAKE_CURRENT_SOURCE_DIR}/run_qemu.cmake")
  set_tests_properties(${name} PROPERTIES LABELS cross TIMEOUT 300)
endfunction()
vsa_add_qemu_test(mcu_session vsa_mcu_session 0 "vsa-mcu session: PASS")
vsa_add_qemu_test(mcu_core vsa_mcu_core 0 "vsa-mcu core: table check ok, config ok")
vsa_add_qemu_test(mcu_heap_guard vsa_mcu_heap_guard 3 "heap used after initialisation \\(malloc after SealHeap\\)")

add_test(NAME mcu_sizes
         COMMAND ${CMAKE_COMMAND} "-DSIZE=${CMAKE_SIZE}"
                 "-DIMAGES=$<TARGET_FILE:vsa_mcu_core>;$<TARGET_FILE:vsa_mcu_session>;$<TARGET_FILE:vsa_mcu_heap_guard>"
                 "-DLIBS=$<TARGET_FILE:vsa_config>;$<TARGET_FILE:vsa_spring>;$<TARGET_FILE:vsa_spring_table_data>;$<TARGET_FILE:vsa_control>"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/sizes.cmake")
set_tests_properties(mcu_sizes PROPERTIES LABELS cross TIMEOUT 60)
