/* Linker memory map for QEMU `mps2-an386` (ARM AN386: Cortex-M4 on MPS2).
 *
 * QEMU hw/arm/mps2.c (AN385/AN386 layout):
 *   0x0000_0000 .. 0x003F_FFFF  ZBT SSRAM1 (4 MiB), mirrored at 0x0040_0000
 *   0x2000_0000 .. 0x203F_FFFF  ZBT SSRAM2&3 (4 MiB), mirrored at 0x2040_0000
 *   0x2100_0000 .. 0x21FF_FFFF  PSRAM (16 MiB, QEMU "system RAM")
 * SSRAM1 is writable RAM in QEMU, but we treat it as FLASH: QEMU's -kernel
 * loader puts the ELF's load segments there and the core fetches the vector
 * table from VTOR = 0. Keeping code "read-only" here mirrors the STM32 layout
 * so the same link.x semantics (.data copied from FLASH to RAM) are exercised.
 */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The STM32F405's map is ../f405/memory.x (`hexa-fc-f405`). */
