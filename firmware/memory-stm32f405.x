/* STM32F405RG: 1 MiB flash at 0x0800_0000 (QEMU's netduinoplus2 and the
 * chip alias it at 0, where the core boots), 128 KiB SRAM1 + SRAM2 at
 * 0x2000_0000 (the 64 KiB CCM RAM at 0x1000_0000 is not used). */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
