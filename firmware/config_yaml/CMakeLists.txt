# SPDX-License-Identifier: Apache-2.0
# vsa::config_yaml: YAML files into the config aggregates (yaml-cpp), with file:line errors. The
# reusable reader (vsa/config_yaml/yaml_config.h) walks any aggregate's Visit(); config_file.h
# loads the actuator config. Used by the firmware application, the plant simulator, the CAN
# backend's bus config and the host tools.
find_package(yaml-cpp REQUIRED)
add_library(vsa_config_yaml src/config_file.cpp)
add_library(vsa::config_yaml ALIAS vsa_config_yaml)
target_include_directories(vsa_config_yaml PUBLIC include)
target_link_libraries(vsa_config_yaml PUBLIC vsa::config yaml-cpp PRIVATE vsa::warnings)
