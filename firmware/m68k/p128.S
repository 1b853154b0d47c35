| p128.S -- fixed.h's wide products for the 68020 image, in place of
| firmware/fixed128.c (the same four functions, the same bits: the portable
| C is the specification, tests/test_p128_m68k.c runs both against
| __int128 on the emulated 68020).  Why by hand: the C passes the product
| through a word array in memory and saves seven registers, thirteen
| stores a call, and these four are called 2.2 M times a fig7d frame; here
| the product stays in registers (two saved in a0/a1, four pushed).
|
|   uint64_t fx_p128_umul_shr(uint64_t a, uint64_t b, int s)      (a b) >> s
|   uint64_t fx_p128_umul_shr_rnd(uint64_t a, uint64_t b, int s)  (a b + 2^(s-1)) >> s
|   int64_t  fx_p128_smul_sar(int64_t a, int64_t b, int s)        floor(a b / 2^s)
|   int64_t  fx_p128_mulq(int64_t a, int64_t b, int s)            floor((a b + 2^(s-1)) / 2^s)
|
| each the low 64 bits of the exact 128-bit value, 0 <= s <= 127 (s >= 1
| for the rounding ones; s = 0 there adds nothing, as the C does).  The ABI:
| a at 4(sp) (high long first), b at 12(sp), s at 20(sp); the result in
| d0 (high) : d1 (low); d0, d1, a0, a1 are the caller's to lose.
|
| The product, w3:w2:w1:w0 = d7:d0:d2:d1, from four 32 x 32 -> 64-bit
| mulu.l; the signed one subtracts 2^64 b when a < 0 and 2^64 a when b < 0
| (mod 2^128).  Then 64 bits at bit s: the longs k = s / 32 .. k + 2 into
| d1, d2, d0 (the longs above w3 are the fill: 0, or all ones for a
| negative signed value), and the shift by r = s mod 32 across them; a
| register shift takes its count mod 64, so a shift by 32 - r = 32 gives 0
| and r = 0 needs no case of its own.

        .text

        .equ    A_HI, 20
        .equ    A_LO, 24
        .equ    B_HI, 28
        .equ    B_LO, 32
        .equ    S, 36           | offsets after the four pushes below

| enter: save d2/d3 in a0/a1, push d4-d7; the product into d7:d0:d2:d1
        .macro  PRODUCT
        move.l  %d2, %a0
        move.l  %d3, %a1
        movem.l %d4-%d7, -(%sp)
        move.l  A_LO(%sp), %d1
        move.l  %d1, %d3
        mulu.l  B_LO(%sp), %d2:%d1      | a_lo b_lo: w1:w0
        mulu.l  B_HI(%sp), %d4:%d3      | a_lo b_hi
        move.l  A_HI(%sp), %d5
        move.l  %d5, %d0
        mulu.l  B_LO(%sp), %d6:%d5      | a_hi b_lo
        mulu.l  B_HI(%sp), %d7:%d0      | a_hi b_hi: w3:w2
        add.l   %d3, %d2                | w1 += (a_lo b_hi).lo
        addx.l  %d4, %d0                | w2 += (a_lo b_hi).hi + carry
        moveq   #0, %d3                 | (moveq leaves X alone)
        addx.l  %d3, %d7
        add.l   %d5, %d2                | w1 += (a_hi b_lo).lo
        addx.l  %d6, %d0
        addx.l  %d3, %d7
        .endm

| the signed product: w3:w2 -= b if a < 0, -= a if b < 0
        .macro  SIGNED
        tst.l   A_HI(%sp)
        bpl.s   1f
        sub.l   B_LO(%sp), %d0
        move.l  B_HI(%sp), %d3
        subx.l  %d3, %d7
1:      tst.l   B_HI(%sp)
        bpl.s   2f
        sub.l   A_LO(%sp), %d0
        move.l  A_HI(%sp), %d3
        subx.l  %d3, %d7
2:
        .endm

| w += 2^(s-1) for s >= 1 (nothing for s = 0): d3 = s - 1
        .macro  ROUND
        move.l  S(%sp), %d3
        subq.l  #1, %d3
        bmi.s   9f                      | s = 0
        moveq   #31, %d4
        and.l   %d3, %d4
        moveq   #1, %d5
        lsl.l   %d4, %d5                | the bit within its long
        lsr.l   #5, %d3                 | the long: 0..3
        moveq   #0, %d4
        tst.l   %d3
        bne.s   1f
        add.l   %d5, %d1                | long 0, carried up
        addx.l  %d4, %d2
        addx.l  %d4, %d0
        addx.l  %d4, %d7
        bra.s   9f
1:      subq.l  #1, %d3
        bne.s   2f
        add.l   %d5, %d2                | long 1
        addx.l  %d4, %d0
        addx.l  %d4, %d7
        bra.s   9f
2:      subq.l  #1, %d3
        bne.s   3f
        add.l   %d5, %d0                | long 2
        addx.l  %d4, %d7
        bra.s   9f
3:      add.l   %d5, %d7                | long 3
9:
        .endm

| d6 = the fill above w3: 0 (unsigned) or w3's sign (signed)
        .macro  FILL_UNSIGNED
        moveq   #0, %d6
        .endm
        .macro  FILL_SIGNED
        move.l  %d7, %d6
        moveq   #31, %d3
        asr.l   %d3, %d6
        .endm

| 64 bits at bit s into d0:d1, restore, return
        .macro  TAKE
        move.l  S(%sp), %d3
        moveq   #31, %d4
        and.l   %d3, %d4                | r
        lsr.l   #5, %d3                 | k
        beq.s   4f                      | k = 0: d1, d2, d0 already
        subq.l  #1, %d3
        bne.s   1f
        move.l  %d2, %d1                | k = 1: w1, w2, w3
        move.l  %d0, %d2
        move.l  %d7, %d0
        bra.s   4f
1:      subq.l  #1, %d3
        bne.s   2f
        move.l  %d0, %d1                | k = 2: w2, w3, fill
        move.l  %d7, %d2
        move.l  %d6, %d0
        bra.s   4f
2:      move.l  %d7, %d1                | k = 3: w3, fill, fill
        move.l  %d6, %d2
        move.l  %d6, %d0
4:      moveq   #32, %d5
        sub.l   %d4, %d5                | 32 - r, in 1..32
        lsr.l   %d4, %d1                | lo = x0 >> r | x1 << (32 - r)
        move.l  %d2, %d6
        lsl.l   %d5, %d6
        or.l    %d6, %d1
        lsr.l   %d4, %d2                | hi = x1 >> r | x2 << (32 - r)
        lsl.l   %d5, %d0
        or.l    %d2, %d0
        movem.l (%sp)+, %d4-%d7
        move.l  %a1, %d3
        move.l  %a0, %d2
        rts
        .endm

        .globl  fx_p128_umul_shr
        .type   fx_p128_umul_shr,@function
fx_p128_umul_shr:
        PRODUCT
        FILL_UNSIGNED
        TAKE
        .size   fx_p128_umul_shr, .-fx_p128_umul_shr

        .globl  fx_p128_umul_shr_rnd
        .type   fx_p128_umul_shr_rnd,@function
fx_p128_umul_shr_rnd:
        PRODUCT
        ROUND
        FILL_UNSIGNED
        TAKE
        .size   fx_p128_umul_shr_rnd, .-fx_p128_umul_shr_rnd

        .globl  fx_p128_smul_sar
        .type   fx_p128_smul_sar,@function
fx_p128_smul_sar:
        PRODUCT
        SIGNED
        FILL_SIGNED
        TAKE
        .size   fx_p128_smul_sar, .-fx_p128_smul_sar

        .globl  fx_p128_mulq
        .type   fx_p128_mulq,@function
fx_p128_mulq:
        PRODUCT
        SIGNED
        ROUND
        FILL_SIGNED
        TAKE
        .size   fx_p128_mulq, .-fx_p128_mulq

        .section .note.GNU-stack,"",@progbits
