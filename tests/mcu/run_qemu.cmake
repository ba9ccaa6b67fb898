# SPDX-License-Identifier: Apache-2.0
# cmake -DQEMU=... -DIMAGE=... -DEXPECT_EXIT=N [-DEXPECT_OUTPUT=regex] -P run_qemu.cmake
# Runs a Cortex-M4F image under qemu-system-arm -M mps2-an386 with semihosting and -icount shift=0
# (1 ns of virtual time per instruction), prints its output, and fails unless the exit status is
# EXPECT_EXIT and the output matches EXPECT_OUTPUT.
execute_process(
  COMMAND "${QEMU}" -M mps2-an386 -nographic -monitor none -serial none
          -semihosting-config enable=on,target=native -icount shift=0 -kernel "${IMAGE}"
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc TIMEOUT 240)
message("${out}${err}")
if(NOT "${rc}" STREQUAL "${EXPECT_EXIT}")
  message(FATAL_ERROR "qemu exit status ${rc}, expected ${EXPECT_EXIT}")
endif()
if(DEFINED EXPECT_OUTPUT AND NOT "${out}${err}" MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "output does not match: ${EXPECT_OUTPUT}")
endif()
