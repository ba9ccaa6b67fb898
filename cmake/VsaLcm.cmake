# SPDX-License-Identifier: Apache-2.0
# LCM from the project venv's wheel (PyPI lcm==1.5.3; host_tools/vsa passes its CMake package on
# CMAKE_PREFIX_PATH), and the lcm-gen rules of our message types. include(VsaLcm) wherever LCM is
# used; the first inclusion finds the package and makes its targets visible to the whole build.
#
# liblcm is linked statically (VSA_LCM_STATIC, default ON): the wheel's library is no Debian
# package, so the installed vsa_firmware (the vsa-firmware .deb, packaging/) must not need it at run
# time, nor a RUNPATH into the wheel or the board's cache sysroot. The wheel's `lcm-static` names a
# GLib2::glib target it never defines: it is defined here from the system's libglib-2.0.so.0
# (Debian libglib2.0-0; found with find_library, which also searches the cross build's sysroot,
# where there is no glib-2.0.pc for pkg-config).
include_guard(GLOBAL)

find_package(lcm 1.5 REQUIRED CONFIG)
option(VSA_LCM_STATIC "Link liblcm statically (no run-time dependency on the wheel's liblcm.so)" ON)
if(VSA_LCM_STATIC AND NOT TARGET GLib2::glib)
  find_library(VSA_GLIB_LIBRARY NAMES glib-2.0 libglib-2.0.so.0)
  if(NOT VSA_GLIB_LIBRARY)
    message(FATAL_ERROR "VSA_LCM_STATIC: libglib-2.0.so.0 not found (Debian libglib2.0-0); "
                        "or configure with -DVSA_LCM_STATIC=OFF to link the wheel's shared liblcm")
  endif()
  add_library(GLib2::glib UNKNOWN IMPORTED GLOBAL)
  set_target_properties(GLib2::glib PROPERTIES IMPORTED_LOCATION "${VSA_GLIB_LIBRARY}")
endif()
foreach(_vsa_lcm_target IN ITEMS lcm lcm-static lcm-gen lcm-coretypes lcm-java)
  if(TARGET ${_vsa_lcm_target})
    set_target_properties(${_vsa_lcm_target} PROPERTIES IMPORTED_GLOBAL TRUE)
  endif()
endforeach()

# Cross builds (cmake/toolchains/aarch64-linux-gnu.cmake) find the target's wheel, whose lcm-gen is
# a target program: generate with the host's instead (the generated code is the same).
if(CMAKE_CROSSCOMPILING)
  set(VSA_HOST_LCM_GEN "" CACHE FILEPATH "The host's lcm-gen, for cross builds")
  if(NOT EXISTS "${VSA_HOST_LCM_GEN}")
    message(FATAL_ERROR "cross build: set VSA_HOST_LCM_GEN to the host's lcm-gen "
                        "(the host venv's site-packages/bin/lcm-gen), got '${VSA_HOST_LCM_GEN}'")
  endif()
  set_target_properties(lcm-gen PROPERTIES IMPORTED_LOCATION "${VSA_HOST_LCM_GEN}"
                                           IMPORTED_LOCATION_RELEASE "${VSA_HOST_LCM_GEN}")
endif()

find_package(Java 17 COMPONENTS Development QUIET)
include(CMakeDependentOption)
cmake_dependent_option(VSA_LCM_JAVA "Build the Java jar of the LCM types (for lcm-spy)" ON
                       "Java_Development_FOUND;TARGET lcm-java" OFF)

# vsa_lcm_types(<target> PACKAGE <package> FILES <type.lcm>...)
# Generates C++, Python and (VSA_LCM_JAVA) Java from the .lcm files, one struct per file named as
# the file. <target> is an INTERFACE library: linking it gives the C++ headers and liblcm
# (static: VSA_LCM_STATIC).
# The generated code goes into the build tree (never into git), one folder per language:
#   <build>/lcmtypes/cpp/<package>/<type>.hpp
#   <build>/lcmtypes/python/<package>/<type>.py   (vsa_host.lcm_util finds it from VSA_BUILD)
#   <build>/lcmtypes/java/<package>.jar           (on CLASSPATH, lcm-spy decodes the types)
function(vsa_lcm_types target)
  cmake_parse_arguments(ARG "" "PACKAGE" "FILES" ${ARGN})
  if(NOT ARG_PACKAGE OR NOT ARG_FILES)
    message(FATAL_ERROR "vsa_lcm_types(${target}): needs PACKAGE <name> and FILES <type.lcm>...")
  endif()
  set(_cpp "${CMAKE_BINARY_DIR}/lcmtypes/cpp")
  set(_py "${CMAKE_BINARY_DIR}/lcmtypes/python")
  set(_java "${CMAKE_BINARY_DIR}/lcmtypes/java")
  set(_sources "")
  set(_cpp_out "")
  set(_py_out "${_py}/${ARG_PACKAGE}/__init__.py")
  set(_java_src "")
  foreach(_file IN LISTS ARG_FILES)
    get_filename_component(_abs "${_file}" ABSOLUTE)
    get_filename_component(_type "${_file}" NAME_WE)
    file(READ "${_abs}" _text)
    if(NOT _text MATCHES "package[ \t\r\n]+${ARG_PACKAGE}[ \t\r\n]*;")
      message(FATAL_ERROR "${_file}: must declare 'package ${ARG_PACKAGE};'")
    endif()
    if(NOT _text MATCHES "struct[ \t\r\n]+${_type}[ \t\r\n{]")
      message(FATAL_ERROR "${_file}: must define 'struct ${_type}' (one struct per file, named as the file)")
    endif()
    list(APPEND _sources "${_abs}")
    list(APPEND _cpp_out "${_cpp}/${ARG_PACKAGE}/${_type}.hpp")
    list(APPEND _py_out "${_py}/${ARG_PACKAGE}/${_type}.py")
    list(APPEND _java_src "${_java}/src/${ARG_PACKAGE}/${_type}.java")
  endforeach()

  add_custom_command(
    OUTPUT ${_cpp_out}
    COMMAND "${CMAKE_COMMAND}" -E rm -rf "${_cpp}/${ARG_PACKAGE}"
    COMMAND lcm-gen --cpp --cpp-std=c++11 --cpp-hpath "${_cpp}" ${_sources}
    DEPENDS ${_sources} lcm-gen
    COMMENT "lcm-gen: C++ headers of ${ARG_PACKAGE}"
    VERBATIM)
  # The package's __init__.py lists every type: regenerate the whole package at once.
  add_custom_command(
    OUTPUT ${_py_out}
    COMMAND "${CMAKE_COMMAND}" -E rm -rf "${_py}/${ARG_PACKAGE}"
    COMMAND lcm-gen --python --ppath "${_py}" ${_sources}
    DEPENDS ${_sources} lcm-gen
    COMMENT "lcm-gen: Python package ${ARG_PACKAGE}"
    VERBATIM)
  set(_outputs ${_cpp_out} ${_py_out})

  if(VSA_LCM_JAVA)
    get_target_property(_lcm_jar lcm-java JAR_FILE)
    set(_jar "${_java}/${ARG_PACKAGE}.jar")
    add_custom_command(
      OUTPUT ${_jar}
      COMMAND "${CMAKE_COMMAND}" -E rm -rf "${_java}/src/${ARG_PACKAGE}" "${_java}/classes"
      COMMAND lcm-gen --java --jpath "${_java}/src" ${_sources}
      COMMAND "${Java_JAVAC_EXECUTABLE}" -nowarn -encoding UTF-8 -cp "${_lcm_jar}"
              -d "${_java}/classes" ${_java_src}
      COMMAND "${Java_JAR_EXECUTABLE}" cf "${_jar}" -C "${_java}/classes" .
      DEPENDS ${_sources} lcm-gen
      COMMENT "lcm-gen + javac: ${ARG_PACKAGE}.jar (for lcm-spy)"
      VERBATIM)
    list(APPEND _outputs ${_jar})
  endif()

  add_custom_target(${target}_generate ALL DEPENDS ${_outputs})
  add_library(${target} INTERFACE)
  target_include_directories(${target} SYSTEM INTERFACE "${_cpp}")
  if(VSA_LCM_STATIC)  # the option is a cache variable: seen from every directory, unlike a plain set()
    target_link_libraries(${target} INTERFACE lcm-static)
  else()
    target_link_libraries(${target} INTERFACE lcm)
  endif()
  add_dependencies(${target} ${target}_generate)
endfunction()
