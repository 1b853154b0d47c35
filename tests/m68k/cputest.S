| cputest.S -- a 68020 image for tests/test_cpu68k.c: each case, chosen by
| the front-panel switches, exercises one part of the CPU binding (the port
| window, the SCU, DMA, the drum, the faults).  Linked by cputest.ld, which
| gives it the layout symbols a firmware image has (__image_end, overlays).

        .equ    PORT, 0xFFFF8000        | HW68_PORT(p) = PORT + 2p, p < 0x4000
        .equ    CON, PORT + 0x00
        .equ    RDR_UNIT, PORT + 0x10
        .equ    RDR_DATA, PORT + 0x12
        .equ    LPT, PORT + 0x20
        .equ    SWITCHES, PORT + 0x30
        .equ    PHASE, PORT + 0x32
        .equ    VAL_LO, PORT + 0x34
        .equ    VAL_HI, PORT + 0x36
        .equ    KEY, PORT + 0x38
        .equ    CLK_LO, PORT + 0x40
        .equ    CLK_HI, PORT + 0x42
        .equ    DSP_CSR, PORT + 0x80
        .equ    DSP_X, PORT + 0x82
        .equ    DSP_Y, PORT + 0x84
        .equ    DSP_MASK, PORT + 0x86
        .equ    DSP_DATA, PORT + 0x88
        .equ    SCU, 0xFFFD0000
        .equ    SCU_HALT, SCU + 0x00
        .equ    SCU_CORE, SCU + 0x02
        .equ    SCU_HEAP, SCU + 0x04
        .equ    SCU_STACK, SCU + 0x06
        .equ    SCU_SPTOP, SCU + 0x08
        .equ    SCU_DMA_PORT, SCU + 0x0C
        .equ    SCU_DMA_ADDR, SCU + 0x0E
        .equ    SCU_DMA_COUNT, SCU + 0x10
        .equ    SCU_DMA_GO, SCU + 0x12
        .equ    SCU_DRUM_HI, SCU + 0x14
        .equ    SCU_DRUM_LO, SCU + 0x16
        .equ    SCU_DRUM_CORE, SCU + 0x18
        .equ    SCU_DRUM_COUNT, SCU + 0x1A
        .equ    SCU_DRUM_GO, SCU + 0x1C

        .section .vectors,"a"
        .long   __image_end
        .long   _start

        .text
        .globl  _start
_start:
        move.l  SCU_SPTOP, %sp
        move.w  SWITCHES, %d0
        cmp.w   #NCASES, %d0
        bcc     bad_case
        add.w   %d0, %d0
        move.w  table(%pc,%d0.w), %d0
        jmp     table(%pc,%d0.w)
table:
        .word   c_io - table, c_bus - table, c_illegal - table, c_div0 - table
        .word   c_loop - table, c_stack - table, c_return - table, c_halt2 - table
        .word   c_halt5 - table, c_halt77 - table, c_oddpc - table, c_byteport - table
        .word   c_noport - table, c_scubad - table, c_settings - table, c_drum - table
        .word   c_drumbad - table
        .equ    NCASES, 17

bad_case:
        move.w  #5, SCU_HALT
        bra.s   .

| 0: the devices through the port window and the DMA channel
c_io:
        lea     msg(%pc), %a0
1:      move.b  (%a0)+, %d0
        beq.s   2f
        move.w  %d0, CON
        bra.s   1b
2:      move.w  #0x50, LPT              | 'P'
        move.w  #0x0A, LPT
        move.w  #0, RDR_UNIT
        move.w  RDR_DATA, %d0           | the tape's first byte, to the printer
        move.w  %d0, LPT
        move.w  #0x5678, VAL_LO
        move.w  #0x1234, VAL_HI
        move.w  #1, KEY                 | measurement 1 = 0x12345678
        move.w  #1, PHASE               | READ
        move.w  CLK_LO, %d1             | the clock counts the accesses so far
        move.w  CLK_HI, %d2
        move.w  %d1, VAL_LO
        move.w  %d2, VAL_HI
        move.w  #2, KEY                 | measurement 2 = the clock
        move.w  #1, DSP_CSR             | auto-increment, RG16
        move.w  #3, DSP_MASK            | R and G
        move.w  #0, DSP_X
        move.w  #3, DSP_Y
        move.w  #0x44, SCU_DMA_PORT     | DSP_DATA
        lea     words(%pc), %a0
        move.l  %a0, %d0
        lsr.l   #1, %d0
        move.w  %d0, SCU_DMA_ADDR       | the table's core word
        move.w  #4, SCU_DMA_COUNT
        move.w  #0, SCU_DMA_GO          | HW_DMA_OUT
        move.w  #6, PHASE               | DONE
        move.w  #0, SCU_HALT
        bra.s   .
        .even
words:  .word   0x0102, 0x0304, 0x0506, 0x0708
msg:    .asciz  "hi\n"
        .even

| 1: a read outside core and the windows
        .type   c_bus,@function
c_bus:  move.w  0x00F00000, %d0
        bra.s   .
        .size   c_bus, .-c_bus
| 2: an illegal instruction
        .type   c_illegal,@function
c_illegal:
        .word   0x4AFC
        bra.s   .
        .size   c_illegal, .-c_illegal
| 3: divide by zero
c_div0: moveq   #0, %d1
        moveq   #7, %d0
        divu.w  %d1, %d0
        bra.s   .
| 4: a runaway loop
c_loop: bra.s   c_loop
| 5: unbounded recursion
c_stack:
        move.l  %d0, -(%sp)
        bsr.s   c_stack
        bra.s   .
| 6: the entry returns (what crt0 does after fw_main)
c_return:
        move.w  #0xFFFF, SCU_HALT
        bra.s   .
| 7-9: halts
c_halt2:
        move.w  #2, SCU_HALT
        bra.s   .
c_halt5:
        move.w  #5, SCU_HALT
        bra.s   .
c_halt77:
        move.w  #77, SCU_HALT
        bra.s   .
| 10: a jump to an odd address
c_oddpc:
        lea     c_oddpc+1(%pc), %a0
        jmp     (%a0)
| 11: a byte access to the port window
c_byteport:
        move.b  #0x41, CON
        bra.s   .
| 12: a port no device decodes
c_noport:
        move.w  PORT + 0x300, %d0       | port 0x180
        bra.s   .
| 13: an SCU register that does not exist
c_scubad:
        move.w  SCU + 0x40, %d0
        bra.s   .
| 14: the machine's settings, reported as measurements 3, 4, 5
c_settings:
        move.w  SCU_CORE, VAL_LO
        move.w  #0, VAL_HI
        move.w  #3, KEY
        move.w  SCU_HEAP, VAL_LO
        move.w  #4, KEY
        move.w  SCU_STACK, VAL_LO
        move.w  #5, KEY
        move.l  %sp, %d0                | and the stack pointer at start (6)
        move.w  %d0, VAL_LO
        swap    %d0
        move.w  %d0, VAL_HI
        move.w  #6, KEY
        move.w  #0, SCU_HALT
        bra.s   .
| 15: the drum: overlay 0, call it, overlay 1, call it
c_drum:
        moveq   #0, %d7
        bsr.s   load
        jsr     __ovl_base
        moveq   #1, %d7
        bsr.s   load
        jsr     __ovl_base
        move.w  SCU_DRUM_GO, VAL_LO     | the overlay in core
        move.w  #0, VAL_HI
        move.w  #8, KEY
        move.w  #0, SCU_HALT
        bra.s   .
load:   lea     ovl_table(%pc), %a0
        move.l  %d7, %d0
        lsl.l   #3, %d0
        move.l  0(%a0,%d0.l), %d1       | drum word address
        move.w  %d1, SCU_DRUM_LO
        swap    %d1
        move.w  %d1, SCU_DRUM_HI
        move.l  4(%a0,%d0.l), %d1       | words
        move.w  %d1, SCU_DRUM_COUNT
        move.l  #__ovl_base, %d1
        lsr.l   #1, %d1
        move.w  %d1, SCU_DRUM_CORE
        move.w  %d7, SCU_DRUM_GO
        rts
| 16: a drum transfer beyond the overlay region
c_drumbad:
        move.w  #0, SCU_DRUM_HI
        move.w  #0, SCU_DRUM_LO
        move.w  #0x7000, SCU_DRUM_COUNT
        move.w  #0, SCU_DRUM_CORE
        move.w  #0, SCU_DRUM_GO
        bra.s   .

| the overlays: each records its own mark as measurement 7
        .section .ovl_a_text,"ax"
        move.w  #0xA, VAL_LO
        move.w  #0, VAL_HI
        move.w  #7, KEY
        rts
        .section .ovl_b_text,"ax"
        move.w  #0xB, VAL_LO
        move.w  #0, VAL_HI
        move.w  #7, KEY
        rts
        .word   0, 0, 0, 0              | longer than overlay a

        .section .note.GNU-stack,"",@progbits
