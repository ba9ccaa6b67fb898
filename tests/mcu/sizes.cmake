# SPDX-License-Identifier: Apache-2.0
# cmake -DSIZE=arm-none-eabi-size -DIMAGES="a.elf;b.elf" -DLIBS="libx.a;..." -P sizes.cmake
# Prints text / data / bss of each image, and of each core library (its objects' totals).
execute_process(COMMAND "${SIZE}" ${IMAGES} OUTPUT_VARIABLE images RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${SIZE} failed on ${IMAGES}")
endif()
message("images (bytes):\n${images}")
set(report "core libraries before linking (bytes; the image keeps only what is used):\n")
foreach(lib IN LISTS LIBS)
  execute_process(COMMAND "${SIZE}" -t "${lib}" OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  string(REGEX MATCH "[^\n]*\\(TOTALS\\)" totals "${out}")
  get_filename_component(name "${lib}" NAME)
  string(REGEX REPLACE "\\(TOTALS\\)" "${name}" totals "${totals}")
  string(APPEND report "${totals}\n")
endforeach()
message("${report}")
