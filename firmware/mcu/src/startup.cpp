// SPDX-License-Identifier: Apache-2.0
// Start-up of the Cortex-M4F images: vector table, reset (FPU on, .data copied, .bss zeroed, the
// stack painted, semihosting handles opened, static constructors run), then main and exit(main()).

#include <cstdint>
#include <cstdlib>

#include "semihost.h"
#include "vsa/mcu/runtime.h"

extern "C" {
// From the linker script (mps2_an386.ld).
extern std::uint32_t __data_start, __data_end, __data_load, __bss_start__, __bss_end__;
extern std::uint32_t __stack_bottom, __stack_top;
// newlib / librdimon.
void initialise_monitor_handles(void);
void __libc_init_array(void);
[[noreturn]] void _exit(int status);
// main itself may not be named in C++ (ISO forbids using it): call it by its symbol.
int AppMain(void) asm("main");

// -nostartfiles drops crti/crtn and crtbegin; __libc_init_array still calls _init and _fini, and
// the destructors of function-local statics are registered against __dso_handle.
void _init(void) {}
void _fini(void) {}
void* __dso_handle = nullptr;

[[noreturn]] void ResetInC(void);
void Reset_Handler(void);  // naked: its asm never returns
[[noreturn]] void Fault_Handler(void);
}

namespace {
constexpr std::uint32_t kStackPaint = 0xC5AC5AC5u;
}

extern "C" __attribute__((naked)) void Reset_Handler(void) {
  // The FPU first (CPACR: full access to CP10 and CP11), before any code that might use it.
  asm volatile(
      "ldr r0, =0xE000ED88\n"
      "ldr r1, [r0]\n"
      "orr r1, r1, #(0xF << 20)\n"
      "str r1, [r0]\n"
      "dsb\n"
      "isb\n"
      "b ResetInC\n"
      ".ltorg\n");
}

extern "C" [[noreturn]] void ResetInC(void) {
  volatile std::uint32_t* dst = &__data_start;
  const volatile std::uint32_t* src = &__data_load;
  while (dst < &__data_end) *dst++ = *src++;
  for (volatile std::uint32_t* p = &__bss_start__; p < &__bss_end__;) *p++ = 0;

  // Paint the stack below this frame (with room to spare) for StackHighWaterBytes.
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile std::uint32_t* p = &__stack_bottom; p < sp - 64;) *p++ = kStackPaint;

  initialise_monitor_handles();
  __libc_init_array();
  std::exit(AppMain());
}

extern "C" [[noreturn]] void Fault_Handler(void) {
  vsa::mcu::SemihostWrite0("vsa-mcu: fault (HardFault, MemManage, BusFault or UsageFault)\n");
  _exit(4);
}

namespace vsa::mcu {

std::size_t StackHighWaterBytes() {
  const std::uint32_t* p = &__stack_bottom;
  while (p < &__stack_top && *p == kStackPaint) ++p;
  return static_cast<std::size_t>(reinterpret_cast<const char*>(&__stack_top) -
                                  reinterpret_cast<const char*>(p));
}

void RepaintStack() {
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (volatile std::uint32_t* p = &__stack_bottom; p < sp - 64;) *p++ = kStackPaint;
}

std::size_t StackSizeBytes() {
  return static_cast<std::size_t>(reinterpret_cast<const char*>(&__stack_top) -
                                  reinterpret_cast<const char*>(&__stack_bottom));
}

}  // namespace vsa::mcu

// The Cortex-M4 vector table: initial stack pointer, reset, and the system exceptions (all faults
// report and exit; nothing here uses interrupts).
using Vector = void (*)(void);
extern "C" __attribute__((section(".vectors"), used)) const Vector kVectorTable[16] = {
    reinterpret_cast<Vector>(&__stack_top),
    Reset_Handler,
    Fault_Handler,  // NMI
    Fault_Handler,  // HardFault
    Fault_Handler,  // MemManage
    Fault_Handler,  // BusFault
    Fault_Handler,  // UsageFault
    nullptr, nullptr, nullptr, nullptr,
    Fault_Handler,  // SVCall
    Fault_Handler,  // DebugMonitor
    nullptr,
    Fault_Handler,  // PendSV
    Fault_Handler,  // SysTick (never enabled as an interrupt)
};
