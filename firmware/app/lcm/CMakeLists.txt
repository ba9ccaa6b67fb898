# SPDX-License-Identifier: Apache-2.0
# vsa::app_lcm: the firmware's operator link: what it publishes (telemetry samples, events) as
# plain structs, their LCM channels, the translators to and from the generated vsa_lcm types, and
# the commands of a recorded log keyed to their cycles (--replay), the identity message.
include(VsaLcm)
add_library(vsa_app_lcm src/translate.cpp src/command_log.cpp src/identity.cpp)
add_library(vsa::app_lcm ALIAS vsa_app_lcm)
target_include_directories(vsa_app_lcm PUBLIC include)
target_link_libraries(vsa_app_lcm PUBLIC vsa::lcmtypes vsa::control PRIVATE vsa::warnings)
