/* ARM MPS2 with the AN500 FPGA image (Cortex-M7, QEMU's mps2-an500): code in ZBT SSRAM1 at 0 (where the
   core fetches its vector table), data in ZBT SSRAM2/3 at 0x20000000. QEMU gives 4 MiB of each; the
   regions below are those of a winch-controller chip (STM32H7: 2 MiB flash, 512 KiB AXI SRAM) so that
   an image that would not fit there does not link here either. The stack is its own region (128 KiB,
   an H7's DTCM), painted at reset and measured (board_mps2.cpp). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 2048K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 512K
}
ENTRY(reset_handler)
_stack_size = 128K;
SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
  .text : { *(.text*) *(.rodata*) KEEP(*(.init)) KEEP(*(.fini)) } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  .preinit_array : { PROVIDE_HIDDEN(__preinit_array_start = .); KEEP(*(.preinit_array*)); PROVIDE_HIDDEN(__preinit_array_end = .); } > FLASH
  .init_array : { PROVIDE_HIDDEN(__init_array_start = .); KEEP(*(SORT(.init_array.*))); KEEP(*(.init_array*)); PROVIDE_HIDDEN(__init_array_end = .); } > FLASH
  .fini_array : { PROVIDE_HIDDEN(__fini_array_start = .); KEEP(*(.fini_array*)); PROVIDE_HIDDEN(__fini_array_end = .); } > FLASH
  _data_load = LOADADDR(.data);
  .data : { _data_start = .; *(.data*) . = ALIGN(8); _data_end = .; } > RAM AT > FLASH
  .bss (NOLOAD) : { _bss_start = .; *(.bss*) *(COMMON) . = ALIGN(8); _bss_end = .; end = .; } > RAM
  .stack (NOLOAD) : { . = ALIGN(8); _stack_bottom = .; . += _stack_size; _stack_top = .; } > RAM
}
