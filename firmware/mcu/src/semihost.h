// SPDX-License-Identifier: Apache-2.0
#pragma once

// Semihosting calls of our own, for the paths that must not touch newlib's stdio (it may allocate).

namespace vsa::mcu {

/// SYS_WRITE0: a NUL-terminated string to the host's console.
inline void SemihostWrite0(const char* text) {
  register int op asm("r0") = 0x04;
  register const char* arg asm("r1") = text;
  asm volatile("bkpt 0xAB" : "+r"(op) : "r"(arg) : "memory");
}

}  // namespace vsa::mcu
