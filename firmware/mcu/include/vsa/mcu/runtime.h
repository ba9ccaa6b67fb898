// SPDX-License-Identifier: Apache-2.0
#pragma once

// The bare-metal runtime of the Cortex-M4F images (start-up in startup.cpp, heap guard in
// heap_guard.cpp): what a program on the target may ask of it. No OS; output through semihosting.

#include <cstddef>
#include <cstdint>

namespace vsa::mcu {

/// Ends initialisation: from now on any allocation (malloc, calloc, realloc, new, stdio's) and any
/// heap growth prints "vsa-mcu: heap used after initialisation" through semihosting and exits with
/// kHeapAfterInitExitCode. Call it once every object the program needs exists.
void SealHeap();
/// Bytes the heap grew by before SealHeap (0 if nothing allocated).
std::size_t HeapBytesAtSeal();
inline constexpr int kHeapAfterInitExitCode = 3;

/// Deepest use of the main stack so far, in bytes: the stack is painted at reset, and this scans
/// for the first word no longer holding the paint.
std::size_t StackHighWaterBytes();
std::size_t StackSizeBytes();
/// Paints the stack again below the caller's frame, so that StackHighWaterBytes measures from here
/// on (e.g. the control cycle alone, without initialisation). Call it from a shallow frame.
void RepaintStack();

/// SysTick as a free-running 24-bit down-counter on the processor clock. Under QEMU with
/// `-icount shift=0` the virtual clock advances 1 ns per instruction, so one tick is
/// InstructionsPerTick() instructions (measured by CalibrateInstructionsPerTick).
void StartTickCounter();
inline std::uint32_t TickNow() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u); }
/// Ticks elapsed from `start` to `end` (readings of TickNow, less than 2^24 ticks apart).
inline std::uint32_t TicksBetween(std::uint32_t start, std::uint32_t end) {
  return (start - end) & 0x00FFFFFFu;
}
/// Runs a loop of a known instruction count and returns instructions per tick (x 1000).
std::uint32_t CalibrateMilliInstructionsPerTick();

}  // namespace vsa::mcu
