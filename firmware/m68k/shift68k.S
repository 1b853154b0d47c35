| shift68k.S -- the 64-bit shifts by a variable count for the 68020 image:
| __ashldi3, __lshrdi3, __ashrdi3, the helpers gcc calls for "x << n",
| "x >> n" on 64-bit values (the 68k has no 64-bit shift).  They take the
| place of libgcc's generic C versions (linked before -lgcc): register-only,
| about a third of their instructions.  The ABI: the value's high long at
| 4(sp), its low long at 8(sp), the count (0..63; C leaves larger counts
| undefined) at 12(sp); the result in d0 (high) : d1 (low); d0, d1, a0, a1
| may be clobbered, so d2/d3 are parked in a0/a1, not pushed.
| Register shifts take their count mod 64, so a count of 32..63 in lsl.l
| gives 0 -- used below for the cross-long parts.

        .text

        .globl  __ashldi3
        .type   __ashldi3,@function
__ashldi3:
        movem.l 4(%sp),%d0-%d1          | d0 = high, d1 = low
        move.l  %d2,%a0
        move.l  12(%sp),%d2             | n
        cmp.l   #32,%d2
        bcc.s   2f
        move.l  %d3,%a1
        lsl.l   %d2,%d0                 | high << n
        move.l  %d1,%d3
        lsl.l   %d2,%d1                 | low << n
        neg.l   %d2
        add.l   #32,%d2                 | 32 - n, in 1..32
        lsr.l   %d2,%d3                 | the low bits that move up (0 when n = 0)
        or.l    %d3,%d0
        move.l  %a1,%d3
        move.l  %a0,%d2
        rts
2:      sub.l   #32,%d2
        move.l  %d1,%d0
        lsl.l   %d2,%d0
        moveq   #0,%d1
        move.l  %a0,%d2
        rts
        .size   __ashldi3, .-__ashldi3

        .globl  __lshrdi3
        .type   __lshrdi3,@function
__lshrdi3:
        movem.l 4(%sp),%d0-%d1
        move.l  %d2,%a0
        move.l  12(%sp),%d2
        cmp.l   #32,%d2
        bcc.s   2f
        move.l  %d3,%a1
        lsr.l   %d2,%d1                 | low >> n
        move.l  %d0,%d3
        lsr.l   %d2,%d0                 | high >> n
        neg.l   %d2
        add.l   #32,%d2
        lsl.l   %d2,%d3                 | the high bits that move down
        or.l    %d3,%d1
        move.l  %a1,%d3
        move.l  %a0,%d2
        rts
2:      sub.l   #32,%d2
        move.l  %d0,%d1
        lsr.l   %d2,%d1
        moveq   #0,%d0
        move.l  %a0,%d2
        rts
        .size   __lshrdi3, .-__lshrdi3

        .globl  __ashrdi3
        .type   __ashrdi3,@function
__ashrdi3:
        movem.l 4(%sp),%d0-%d1
        move.l  %d2,%a0
        move.l  12(%sp),%d2
        cmp.l   #32,%d2
        bcc.s   2f
        move.l  %d3,%a1
        lsr.l   %d2,%d1                 | low >> n (logical)
        move.l  %d0,%d3
        asr.l   %d2,%d0                 | high >> n (arithmetic)
        neg.l   %d2
        add.l   #32,%d2
        lsl.l   %d2,%d3
        or.l    %d3,%d1
        move.l  %a1,%d3
        move.l  %a0,%d2
        rts
2:      sub.l   #32,%d2
        move.l  %d0,%d1
        asr.l   %d2,%d1
        add.l   %d0,%d0                 | the sign into X and C
        subx.l  %d0,%d0                 | 0 or -1
        move.l  %a0,%d2
        rts
        .size   __ashrdi3, .-__ashrdi3

        .section .note.GNU-stack,"",@progbits
