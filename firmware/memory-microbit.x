/* QEMU's microbit (BBC micro:bit, nRF51822-QFAA): 256 KiB flash at
 * 0x0000_0000, 16 KiB RAM at 0x2000_0000, the sizes of the chip. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 16K
}
