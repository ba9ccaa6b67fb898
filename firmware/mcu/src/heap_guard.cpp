// SPDX-License-Identifier: Apache-2.0
// The heap for initialisation only: our _sbrk (librdimon's is weak) grows the heap from the
// linker's `end` towards the stack until SealHeap; after that any growth is a bug in the control
// path, reported loudly and fatally rather than left to a NULL check nobody makes.

#include <cerrno>
#include <cstddef>
#include <cstdint>

#include "semihost.h"
#include "vsa/mcu/runtime.h"

extern "C" {
extern char end;                    // linker script: first byte after .bss
extern std::uint32_t __stack_bottom;
[[noreturn]] void _exit(int status);
void* _sbrk(std::ptrdiff_t increment);
}

namespace {
char* g_break = &end;
bool g_sealed = false;
std::size_t g_bytes_at_seal = 0;
}  // namespace

extern "C" void* _sbrk(std::ptrdiff_t increment) {
  if (g_sealed && increment != 0) {
    vsa::mcu::SemihostWrite0("vsa-mcu: heap used after initialisation (malloc after SealHeap): exiting\n");
    _exit(vsa::mcu::kHeapAfterInitExitCode);
  }
  char* const limit = reinterpret_cast<char*>(&__stack_bottom);
  if (increment > limit - g_break) {
    errno = ENOMEM;
    return reinterpret_cast<void*>(-1);
  }
  char* const previous = g_break;
  g_break += increment;
  return previous;
}

namespace vsa::mcu {

void SealHeap() {
  g_sealed = true;
  g_bytes_at_seal = static_cast<std::size_t>(g_break - &end);
}

std::size_t HeapBytesAtSeal() { return g_bytes_at_seal; }

}  // namespace vsa::mcu
