/* QEMU mps2-an386 (ARM AN386, Cortex-M4 with FPU): ZBT SSRAM1 at 0 holds
   the code and vector table, SSRAM2/3 at 0x20000000 the data and stack. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
