# SPDX-License-Identifier: Apache-2.0
# vsa::plant_hal_link: the plant's ports translated to the control core's ports (header only).
add_library(vsa_plant_hal_link INTERFACE)
add_library(vsa::plant_hal_link ALIAS vsa_plant_hal_link)
target_include_directories(vsa_plant_hal_link INTERFACE include)
target_link_libraries(vsa_plant_hal_link INTERFACE vsa::plant vsa::control)
