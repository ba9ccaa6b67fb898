# SPDX-License-Identifier: Apache-2.0
# cmake -DSOURCE_DIR=... -DOUT_DIR=... -DBASE_VERSION=0.1.0 -P package_info.cmake
# Writes OUT_DIR/package_info.cmake (VSA_PACKAGE_VERSION, VSA_GIT_DESCRIBE, VSA_GIT_COMMIT) and
# OUT_DIR/BUILD, each only when its text changed.
#
# The Debian version, from git describe:
#   a tag vX.Y.Z, N commits on:      X.Y.Z+N.gHASH    (at the tag itself: X.Y.Z)
#   no tag yet:                      BASE~C.gHASH     BASE = project(VERSION), C = commits in HEAD;
#                                    `~` sorts before BASE, so a later tag vBASE is newer, and C
#                                    grows along the history, so dpkg sees each build as an upgrade
#   local changes:                   ... .dirty appended
#   no git:                          BASE
# Every one is a valid Debian version (digits first; only [0-9A-Za-z.+~]).
set(_describe "")
set(_commit "")
set(_version "${BASE_VERSION}")
find_package(Git QUIET)
if(GIT_EXECUTABLE)
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" describe --always --dirty --tags
                  OUTPUT_VARIABLE _describe OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc ERROR_QUIET)
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse HEAD
                  OUTPUT_VARIABLE _commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" describe --tags --long --dirty --match "v[0-9]*"
                  OUTPUT_VARIABLE _long OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _long_rc ERROR_QUIET)
  if(_long_rc EQUAL 0 AND _long MATCHES "^v([0-9][0-9A-Za-z.+~]*)-([0-9]+)-g([0-9a-f]+)(-dirty)?$")
    set(_version "${CMAKE_MATCH_1}")
    if(NOT CMAKE_MATCH_2 EQUAL 0 OR CMAKE_MATCH_4)
      string(APPEND _version "+${CMAKE_MATCH_2}.g${CMAKE_MATCH_3}")
    endif()
    if(CMAKE_MATCH_4)
      string(APPEND _version ".dirty")
    endif()
  elseif(_commit MATCHES "^[0-9a-f]+$")
    execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-list --count HEAD
                    OUTPUT_VARIABLE _count OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    string(SUBSTRING "${_commit}" 0 7 _short)
    set(_version "${BASE_VERSION}~${_count}.g${_short}")
    if(_describe MATCHES "-dirty$")
      string(APPEND _version ".dirty")
    endif()
  endif()
endif()
if(NOT _version MATCHES "^[0-9][0-9A-Za-z.+~]*$")
  message(FATAL_ERROR "package_info: '${_version}' is not a valid Debian version (from git describe '${_long}')")
endif()

function(_write_if_changed path text)
  set(_old "")
  if(EXISTS "${path}")
    file(READ "${path}" _old)
  endif()
  if(NOT _old STREQUAL text)
    file(WRITE "${path}" "${text}")
  endif()
endfunction()
_write_if_changed("${OUT_DIR}/package_info.cmake"
  "set(VSA_PACKAGE_VERSION \"${_version}\")\nset(VSA_GIT_DESCRIBE \"${_describe}\")\nset(VSA_GIT_COMMIT \"${_commit}\")\n")
_write_if_changed("${OUT_DIR}/BUILD"
  "package_version=${_version}\ngit_describe=${_describe}\ngit_commit=${_commit}\n")
message(STATUS "vsa-firmware ${_version} (git describe ${_describe})")
