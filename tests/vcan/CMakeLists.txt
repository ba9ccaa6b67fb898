# SPDX-License-Identifier: Apache-2.0
# The vcan tier (ctest label `vcan`): SocketCAN through a real vcan0. Where the kernel has no CAN
# (these machines), host_tools/vm/vcan-run runs each entry in a small QEMU VM with vcan0/vcan1 up
# (where the host has vcan, on the host). One VM boot per ctest entry, so each entry is a whole
# program, not one ctest per gtest case. Writable directories are passed with --share-rw.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(VSA_VCAN_RUN ${PROJECT_SOURCE_DIR}/host_tools/vm/vcan-run)
set(VSA_VCAN_OUT ${CMAKE_CURRENT_BINARY_DIR}/out)

function(vsa_add_vcan_program name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE vsa::hal_socketcan vsa::rt vsa::warnings)
  target_compile_definitions(${name} PRIVATE VSA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             VSA_BINARY_DIR="${PROJECT_BINARY_DIR}")
endfunction()

vsa_add_vcan_program(vcan_transport_test vcan_transport_test.cpp)
target_link_libraries(vcan_transport_test PRIVATE GTest::gtest GTest::gtest_main)
vsa_add_vcan_program(vcan_drives_test vcan_drives_test.cpp)
target_link_libraries(vcan_drives_test PRIVATE GTest::gtest GTest::gtest_main)
add_dependencies(vcan_drives_test vsa_can_drives)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
vsa_add_vcan_program(vsa_can_loop_bench can_loop_bench.cpp)
target_link_libraries(vsa_can_loop_bench PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)

add_test(NAME vcan_transport COMMAND ${VSA_VCAN_RUN} --timeout 600 -- $<TARGET_FILE:vcan_transport_test>)
add_test(NAME vcan_drives COMMAND ${VSA_VCAN_RUN} --timeout 1200 -- $<TARGET_FILE:vcan_drives_test>)
add_test(NAME vcan_candump
         COMMAND ${VSA_VCAN_RUN} --timeout 900 --share-rw ${VSA_VCAN_OUT}/candump --
                 sh ${CMAKE_CURRENT_SOURCE_DIR}/candump_session.sh ${PROJECT_BINARY_DIR}
                    ${CMAKE_CURRENT_SOURCE_DIR}/can_bus_vcan.yaml ${VSA_VCAN_OUT}/candump ${Python3_EXECUTABLE})
set_tests_properties(vcan_transport vcan_drives vcan_candump PROPERTIES LABELS vcan TIMEOUT 1300)

# Numbers, not assertions: `ctest -L benchmark -V` prints them.
add_test(NAME vcan_bench
         COMMAND ${VSA_VCAN_RUN} --timeout 900 --share-rw ${VSA_VCAN_OUT}/bench --
                 sh ${CMAKE_CURRENT_SOURCE_DIR}/run_bench.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                    ${VSA_VCAN_OUT}/bench)
set_tests_properties(vcan_bench PROPERTIES LABELS benchmark TIMEOUT 1000)
add_subdirectory(closed_loop)
