// SPDX-License-Identifier: Apache-2.0
// The heap guard on the target: allocations during initialisation work, SealHeap ends
// initialisation, and the next malloc must print "heap used after initialisation (malloc" and exit
// with vsa::mcu::kHeapAfterInitExitCode (ctest checks both). The block asked for fits the one freed
// during initialisation, so only the malloc guard, not the heap's growth, can catch it. Reaching
// the end is the failure.

#include <cstdio>
#include <cstdlib>

#include "vsa/mcu/runtime.h"

int main() {
  void* during_init = std::malloc(256);
  std::printf("vsa-mcu heap guard: malloc during initialisation %s; freed; sealing the heap\n",
              during_init != nullptr ? "ok" : "FAILED");
  std::free(during_init);
  vsa::mcu::SealHeap();
  volatile std::size_t bytes = 16;  // served by the freed block: no sbrk
  void* after = std::malloc(bytes);
  std::printf("vsa-mcu heap guard: FAIL: malloc after initialisation returned %p\n", after);
  return 0;
}
