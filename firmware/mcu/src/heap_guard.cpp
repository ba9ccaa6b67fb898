// SPDX-License-Identifier: Apache-2.0
// The heap for initialisation only. Two guards, both loud and fatal after SealHeap (a bug in the
// control path, not left to a NULL check nobody makes):
//   _malloc_r, wrapped (-Wl,--wrap=_malloc_r): every allocation newlib makes, malloc, calloc,
//     realloc, operator new and stdio's own, including those a freed block would have served;
//   _sbrk (ours; librdimon's is weak): the heap cannot grow, whoever asks.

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
struct _reent;
void* __real__malloc_r(struct _reent* reent, std::size_t bytes);
void* __wrap__malloc_r(struct _reent* reent, std::size_t bytes);
}

namespace {
char* g_break = &end;
bool g_sealed = false;
std::size_t g_bytes_at_seal = 0;

[[noreturn]] void HeapAfterInit(const char* what) {
  vsa::mcu::SemihostWrite0("vsa-mcu: heap used after initialisation (");
  vsa::mcu::SemihostWrite0(what);
  vsa::mcu::SemihostWrite0(" after SealHeap): exiting\n");
  _exit(vsa::mcu::kHeapAfterInitExitCode);
}
}  // namespace

extern "C" void* __wrap__malloc_r(struct _reent* reent, std::size_t bytes) {
  if (g_sealed) HeapAfterInit("malloc");
  return __real__malloc_r(reent, bytes);
}

extern "C" void* _sbrk(std::ptrdiff_t increment) {
  if (g_sealed && increment != 0) HeapAfterInit("sbrk");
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
