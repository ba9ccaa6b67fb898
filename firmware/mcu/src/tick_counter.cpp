// SPDX-License-Identifier: Apache-2.0
// SysTick as an instruction counter under QEMU -icount shift=0 (see runtime.h).

#include <cstdint>

#include "vsa/mcu/runtime.h"

namespace {
volatile std::uint32_t& Reg(std::uint32_t address) { return *reinterpret_cast<volatile std::uint32_t*>(address); }
constexpr std::uint32_t kSysTickCsr = 0xE000E010u, kSysTickRvr = 0xE000E014u, kSysTickCvr = 0xE000E018u;
}  // namespace

namespace vsa::mcu {

void StartTickCounter() {
  Reg(kSysTickCsr) = 0;
  Reg(kSysTickRvr) = 0x00FFFFFFu;
  Reg(kSysTickCvr) = 0;
  Reg(kSysTickCsr) = 0x5u;  // CLKSOURCE = processor clock, ENABLE; no interrupt
}

std::uint32_t CalibrateMilliInstructionsPerTick() {
  // 2 instructions an iteration (subs, bne), 1,000,000 iterations: 2,000,000 instructions, plus
  // the two around them.
  constexpr std::uint32_t kIterations = 1000000u;
  std::uint32_t counter = kIterations;
  const std::uint32_t start = TickNow();
  asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(counter)
      :
      : "cc");
  const std::uint32_t ticks = TicksBetween(start, TickNow());
  return ticks == 0 ? 0u : static_cast<std::uint32_t>(2000000ull * 1000ull / ticks);
}

}  // namespace vsa::mcu
