# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets (VSA_FUZZ=ON, clang; preset host-fuzz builds only these and what they link).
# One target per file; seed corpora in corpus/<target>/. `host_tools/vsa test` (tier fuzz) runs
# each for a fixed time: host_tools/vsa test --fuzz-only, VSA_FUZZ_SECONDS for longer runs.
#   can_codec_fuzz        one frame through every CAN Simple decoder
#   can_master_fuzz       the bus master's OnFrame / Fill / Command / bring-up sequence
#   command_gate_fuzz     actuator_command_t -> the signed-command gate -> FromLcm -> Controller::Submit
#   actuator_config_fuzz  ParseActuatorConfig (and its round trip through ActuatorConfigToYaml)
#   can_bus_config_fuzz   ParseCanBusConfig
#   sim_config_fuzz       ParsePlantSimConfig
function(vsa_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} vsa::warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(vsa_fuzzers ${name})
endfunction()

add_custom_target(vsa_fuzzers)
vsa_add_fuzzer(can_codec_fuzz LIBS vsa::can_codec)
vsa_add_fuzzer(can_master_fuzz LIBS vsa::odrive_master)
vsa_add_fuzzer(command_gate_fuzz LIBS vsa::app vsa::app_lcm vsa::spring_table_data)
vsa_add_fuzzer(actuator_config_fuzz LIBS vsa::config_yaml)
vsa_add_fuzzer(can_bus_config_fuzz LIBS vsa::hal_socketcan vsa::odrive_master)
vsa_add_fuzzer(sim_config_fuzz LIBS vsa::plant_config)
