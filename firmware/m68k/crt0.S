| crt0.S -- the 68020 image's reset vectors and start-up (docs/machine.md).
|
| A 68k comes out of reset by loading its stack pointer from address 0 and
| its program counter from address 4.  The machine loads the image into core
| from word 0 and resets the CPU, so these two longs are the first words of
| the image.  The boot stack pointer is the image's end (nothing is pushed
| before the first instruction sets the real one); the real stack top is a
| machine setting (--stack-words), read from the system control unit.

        .section .vectors,"a"
        .long   __image_end             | initial SSP
        .long   _start                  | initial PC

        .text
        .globl  _start
        .type   _start,@function
_start:
        move.l  0xFFFD0008, %sp         | HW68_SCU + HW68_SCU_SPTOP
        jsr     fw_main
        move.w  #0xFFFF, 0xFFFD0000     | HW68_HALT_RETURNED to HW68_SCU_HALT
1:      bra.s   1b
        .size   _start, .-_start

        .section .note.GNU-stack,"",@progbits
