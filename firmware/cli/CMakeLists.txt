# SPDX-License-Identifier: Apache-2.0
# vsa::cli: the command-line vocabulary of the Linux programs (CLI11 checks, one parse step).
find_package(CLI11 CONFIG REQUIRED)
add_library(vsa_cli INTERFACE)
add_library(vsa::cli ALIAS vsa_cli)
target_include_directories(vsa_cli INTERFACE include)
target_link_libraries(vsa_cli INTERFACE CLI11::CLI11)
