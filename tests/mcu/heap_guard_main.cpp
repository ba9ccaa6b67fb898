// SPDX-License-Identifier: Apache-2.0
// The heap guard on the target: a malloc during initialisation works, SealHeap ends initialisation,
// and the next malloc must print "heap used after initialisation" and exit with
// vsa::mcu::kHeapAfterInitExitCode (ctest checks both). Reaching the end is the failure.

#include <cstdio>
#include <cstdlib>

#include "vsa/mcu/runtime.h"

int main() {
  void* during_init = std::malloc(256);
  std::printf("vsa-mcu heap guard: malloc during initialisation %s; sealing the heap\n",
              during_init != nullptr ? "ok" : "FAILED");
  vsa::mcu::SealHeap();
  volatile std::size_t bytes = 4096;  // larger than anything freed: the heap must grow
  void* after = std::malloc(bytes);
  std::printf("vsa-mcu heap guard: FAIL: malloc after initialisation returned %p\n", after);
  return 0;
}
