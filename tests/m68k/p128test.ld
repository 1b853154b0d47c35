/* p128test.ld -- tests/m68k/p128drv.c with the 68020 image's wide products:
 * vectors at 0, code, __image_end, as a firmware image (no overlays). */
OUTPUT_FORMAT("elf32-m68k")
ENTRY(_start)
SECTIONS
{
    . = 0;
    .vectors : { KEEP(*(.vectors)) }
    .text : { *(.text .text.*) *(.rodata .rodata.*) . = ALIGN(4); }
    .data : { *(.data .data.*) }
    .bss : { *(.bss .bss.* COMMON) }
    . = ALIGN(0x1000);
    __image_end = .;
    /DISCARD/ : { *(.comment) *(.note .note.*) *(.eh_frame*) }
}
