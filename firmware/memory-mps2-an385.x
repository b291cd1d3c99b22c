/* QEMU's mps2-an385 (Cortex-M3): code runs from ZBT SSRAM1 at 0x0000_0000
 * (4 MiB in the AN385 image, where the core boots), data from ZBT SSRAM2/3
 * at 0x2000_0000 (4 MiB). The lengths are cut to the sizes of a real
 * Cortex-M3 part, the STM32F103xE (512 KiB flash, 64 KiB SRAM), so that an
 * overflow of such a chip shows here first; on the STM32F103 flash is at
 * 0x0800_0000 (aliased at 0), which only the origin changes. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
