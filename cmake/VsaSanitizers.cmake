# SPDX-License-Identifier: Apache-2.0
# VSA_SANITIZE=address;undefined (a list) instruments every target of the build.
set(VSA_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address;undefined")
if(VSA_SANITIZE)
  list(JOIN VSA_SANITIZE "," _vsa_san)
  add_compile_options(-fsanitize=${_vsa_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_vsa_san})
  if("undefined" IN_LIST VSA_SANITIZE)
    # vptr checks need RTTI, which the portable core is built without (and LCM's header trips them).
    add_compile_options(-fno-sanitize=vptr)
  endif()
endif()

# VSA_FUZZ=ON (clang only, preset host-fuzz): coverage instrumentation for libFuzzer in every
# target; the fuzz targets of tests/fuzz link libFuzzer itself (-fsanitize=fuzzer).
option(VSA_FUZZ "Build the libFuzzer targets of tests/fuzz (clang)" OFF)
if(VSA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VSA_FUZZ needs clang (libFuzzer): configure with preset host-fuzz")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
