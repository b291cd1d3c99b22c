/* The sizes of a real MCU, STM32F407VG: 1 MiB flash, 128 KiB SRAM (the
 * 64 KiB CCM is not used), so that an overflow shows here first. The flash
 * origin is 0x0000_0000 because QEMU's mps2-an386 boots from the
 * flash-like memory there; on the STM32F407 flash is at 0x0800_0000 (and
 * aliased at 0), which only the origin changes. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
