/* SAM3X8E (Arduino DUE): 512 KiB flash at 0x80000 (two banks), 96 KiB SRAM
   seen contiguously at 0x20070000 (SRAM0 64 KiB mirrored below SRAM1 32 KiB). */
MEMORY
{
  FLASH : ORIGIN = 0x00080000, LENGTH = 512K
  RAM   : ORIGIN = 0x20070000, LENGTH = 96K
}
