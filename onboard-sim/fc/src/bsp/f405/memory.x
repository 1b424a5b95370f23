/* The STM32F405's memory map (RM0090 §2.3), for `hexa-fc-f405`.
 *
 * Flash is 1 MiB at 0x0800_0000 (aliased at 0 when booting from flash: the core
 * fetches the vector table there). SRAM1 (112 KiB) and SRAM2 (16 KiB) are contiguous
 * at 0x2000_0000: 128 KiB. The 64 KiB of CCM RAM at 0x1000_0000 is left out: QEMU
 * 7.2's netduinoplus2 does not model it (its SRAM is one 192 KiB block at
 * 0x2000_0000), and linking for 128 KiB keeps the image honest for the real chip.
 */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
