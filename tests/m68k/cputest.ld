/* cputest.ld -- the layout of tests/m68k/cputest.S: a firmware image's
 * (vectors at 0, the overlay region, code; __image_end; overlays on the
 * drum with __load_start_ovl_* / __load_stop_ovl_*), in miniature. */
OUTPUT_FORMAT("elf32-m68k")
ENTRY(_start)
SECTIONS
{
    . = 0;
    .vectors : { KEEP(*(.vectors)) }
    __ovl_base = .;
    OVERLAY : NOCROSSREFS AT (0x10000000)
    {
        .ovl_a { *(.ovl_a_text) }
        .ovl_b { *(.ovl_b_text) }
    }
    __ovl_end = .;
    __load_start_ovl_a = LOADADDR(.ovl_a);
    __load_stop_ovl_a = LOADADDR(.ovl_a) + SIZEOF(.ovl_a);
    __load_start_ovl_b = LOADADDR(.ovl_b);
    __load_stop_ovl_b = LOADADDR(.ovl_b) + SIZEOF(.ovl_b);
    .text : AT (ADDR(.text)) { *(.text) . = ALIGN(2);
        ovl_table = .;
        LONG((LOADADDR(.ovl_a) - 0x10000000) / 2) LONG(SIZEOF(.ovl_a) / 2)
        LONG((LOADADDR(.ovl_b) - 0x10000000) / 2) LONG(SIZEOF(.ovl_b) / 2)
    }
    . = ALIGN(0x1000);
    __image_end = .;
    /DISCARD/ : { *(.comment) *(.note .note.*) }
}
