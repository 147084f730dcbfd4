; Assembler macros the control kernels share (hal/avr/ctl_*.S include this; no C here).
; The products:
; The signed 16 x 16-bit product a b = aH bH 2^16 + (aH bL + bH aL) 2^8 + aL bL, a = \aH:\aL,
; b = \bH:\bL, into or onto the 32-bit p = \p3 \p2 \p1 \p0 (\p1:\p0 and \p3:\p2 register pairs
; for MOVW): the cross terms signed x unsigned by MULSU, whose carry is the product's sign, so
; an SBC folds its sign extension into the top byte. \z holds zero; r1:r0 are clobbered (clear
; r1 before returning). MULS takes r16-r31, MULSU r16-r23.
#ifndef EXO_CTL_ASM_H
#define EXO_CTL_ASM_H

; p3 p2 p1 += (aH bL + bH aL) 2^8
        .macro  S16_CROSS aL, aH, bL, bH, p1, p2, p3, z
        mulsu   \aH, \bL
        sbc     \p3, \z
        add     \p1, r0
        adc     \p2, r1
        adc     \p3, \z
        mulsu   \bH, \aL
        sbc     \p3, \z
        add     \p1, r0
        adc     \p2, r1
        adc     \p3, \z
        .endm

; p = aH bH 2^16 + aL bL (the outer products moved in)
        .macro  S16_OUTER aL, aH, bL, bH, p0, p2
        muls    \aH, \bH
        movw    \p2, r0
        mul     \aL, \bL
        movw    \p0, r0
        .endm

; p += aH bH 2^16 + aL bL
        .macro  S16_OUTER_ADD aL, aH, bL, bH, p0, p1, p2, p3, z
        muls    \aH, \bH
        add     \p2, r0
        adc     \p3, r1
        mul     \aL, \bL
        add     \p0, r0
        adc     \p1, r1
        adc     \p2, \z
        adc     \p3, \z
        .endm

; p = a b
        .macro  S16_MUL aL, aH, bL, bH, p0, p1, p2, p3, z
        S16_OUTER \aL, \aH, \bL, \bH, \p0, \p2
        S16_CROSS \aL, \aH, \bL, \bH, \p1, \p2, \p3, \z
        .endm

; p += a b (modulo 2^32)
        .macro  S16_MAC aL, aH, bL, bH, p0, p1, p2, p3, z
        S16_OUTER_ADD \aL, \aH, \bL, \bH, \p0, \p1, \p2, \p3, \z
        S16_CROSS \aL, \aH, \bL, \bH, \p1, \p2, \p3, \z
        .endm

; a = -a for the 32-bit a = \a3 \a2 \a1 \a0 (modulo 2^32)
        .macro  NEG32 a3, a2, a1, a0
        com     \a3
        com     \a2
        com     \a1
        neg     \a0
        sbci    \a1, 0xff
        sbci    \a2, 0xff
        sbci    \a3, 0xff
        .endm

; push the registers listed; POP_REGS with the same list pops them in the reverse order
        .macro  PUSH_REGS regs:vararg
        .irp    reg, \regs
        push    \reg
        .endr
        .endm
        .macro  POP_REGS reg, rest:vararg
        .ifnb   \rest
        POP_REGS \rest
        .endif
        pop     \reg
        .endm

#endif /* EXO_CTL_ASM_H */
