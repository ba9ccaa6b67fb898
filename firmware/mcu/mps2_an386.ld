/* SPDX-License-Identifier: Apache-2.0 */
/* QEMU's mps2-an386 (Cortex-M4F): 4 MiB of SSRAM1 at 0x0 stands in for flash (code, constants,
   the initial values of .data), 4 MiB of SSRAM2/3 at 0x20000000 for RAM. QEMU loads the ELF's
   segments and boots from the vector table at 0x0 (initial SP, reset handler). */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The main stack, painted at reset and scanned at the end (vsa::mcu::StackHighWaterBytes). */
__stack_size = 32K;

SECTIONS
{
  .vectors : { KEEP(*(.vectors)) } > FLASH

  .text :
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    KEEP(*(.init)) KEEP(*(.fini))
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : { __exidx_start = .; *(.ARM.exidx* .gnu.linkonce.armexidx.*) __exidx_end = .; } > FLASH

  .preinit_array : { PROVIDE_HIDDEN(__preinit_array_start = .); KEEP(*(.preinit_array)) PROVIDE_HIDDEN(__preinit_array_end = .); } > FLASH
  .init_array : { PROVIDE_HIDDEN(__init_array_start = .); KEEP(*(SORT(.init_array.*))) KEEP(*(.init_array)) PROVIDE_HIDDEN(__init_array_end = .); } > FLASH
  .fini_array : { PROVIDE_HIDDEN(__fini_array_start = .); KEEP(*(SORT(.fini_array.*))) KEEP(*(.fini_array)) PROVIDE_HIDDEN(__fini_array_end = .); } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start__ = .;
    *(.bss .bss.*) *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM

  /* The heap (newlib's _sbrk) grows from `end` up to the stack; only initialisation may use it. */
  . = ALIGN(8);
  PROVIDE(end = .);
  PROVIDE(__end__ = .);
}

/* The stack at the top of RAM (symbols only, so arm-none-eabi-size's bss is .bss alone). */
__stack_top = ORIGIN(RAM) + LENGTH(RAM);
__stack_bottom = __stack_top - __stack_size;
ASSERT(end <= __stack_bottom, "RAM overflow: .data + .bss run into the stack")
