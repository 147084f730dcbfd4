; ctl_ik_second_order, the exact law's second-order start, in AVR assembly (declared in
; control/kinematics.h; its derivation and constants in control/kinematics.c and docs/control.md,
; "Second-order start"). Its C twin at the end of control/ctl_kernels.c gives the same return
; value for every input and the same x when it accepts (tests/control/kernels_avr.c).
; avr-gcc ABI as in ctl_kernels.S: arguments from r25:r24 down, r1 zero on return, r2-r17 and
; r28-r29 saved. MULS takes r16-r31, MULSU r16-r23.
;
; The twin's order of work, rearranged where nothing but the return value depends on it:
;   det      c1 s12 - s1 c12 from the link terms' top halves: below det_min it declines at once
;   pass 0   l_i = knot_i - now_i: its bytes 1, 2 into x[i] (x is scratch until it accepts)
;   pass 1   d_i = q_i - now_i, k d_i into x[i], the running sums D, K, L, rho_i (to the stack),
;            max m, max k, the sum of k (a range check declines at once, as the twin's)
;   then     the sum of |K_i| W_i, m2, S; P12, P13, P23; the numerators, 1/det, E, the bound, x
; The stack above the saved registers, deepest first: t, x, knot, det, rho0..2 (read through Y
; after pass 1), and for a while P12, P13, P23; every exit resets it from the stack pointer.

#include "hal/avr/ctl_asm.h"     /* S16_OUTER, S16_OUTER_ADD, S16_CROSS */

; offsets in ctl_so_const_t and ctl_fk_terms_t (asserted in control/ctl_kernels.c)
; (Z walks on from -A2^2 to num)
        .equ    SO_DET_MIN, 0
        .equ    SO_W12, 4
        .equ    SO_MINUS_A2SQ, 6
        .equ    SO_WE, 14
        .equ    SO_SPL, 0x3d    ; the stack pointer's I/O addresses
        .equ    SO_SPH, 0x3e
        .equ    FK_C1_TOP, 2    ; the high halves of c1, s1, c12, s12, c123, s123
        .equ    FK_S1_TOP, 6
        .equ    FK_C12_TOP, 10
        .equ    FK_S12_TOP, 14
        .equ    FK_C123_TOP, 18
        .equ    FK_S123_TOP, 22

        .section .text.ctl_second_order, "ax", @progbits

; hi:lo = -hi:lo (16 bits; z zero)
        .macro  SO_NEG16 lo, hi, z
        neg     \hi
        neg     \lo
        sbc     \hi, \z
        .endm

; hi:lo = |hi:lo| (16 bits: -32768 stays 0x8000, as the twin's uint16)
        .macro  SO_ABS16 lo, hi, z
        sbrs    \hi, 7
        rjmp    1f
        SO_NEG16 \lo, \hi, \z
1:
        .endm

; unless the 32-bit value with top bytes b3:b2 lies in [-2^20, 2^20), to out: (b3:b2) + 0x10
; below 0x20 (b2, b3 in r16-r31, modified)
        .macro  SO_RANGE_2_20 b2, b3, z, out
        subi    \b2, 0xf0
        sbci    \b3, 0xff
        cpi     \b2, 0x20
        cpc     \b3, \z
        brlo    1f
        rjmp    \out
1:
        .endm

; unless the 16-bit value with top byte hi lies in [-4096, 4096), to out: hi + 0x10 below 0x20
; (t in r16-r31)
        .macro  SO_RANGE_4096 hi, t, out
        mov     \t, \hi
        subi    \t, 0xf0
        cpi     \t, 0x20
        brlo    1f
        rjmp    \out
1:
        .endm

; c1:c1h, s1, c12, s12 = the high halves of t's first four terms (Z = t): T1, T2 in Q16 m
        .macro  SO_LINK_TERMS12 c1, c1h, s1, s1h, c12, c12h, s12, s12h
        ldd     \c1, Z+FK_C1_TOP
        ldd     \c1h, Z+FK_C1_TOP+1
        ldd     \s1, Z+FK_S1_TOP
        ldd     \s1h, Z+FK_S1_TOP+1
        ldd     \c12, Z+FK_C12_TOP
        ldd     \c12h, Z+FK_C12_TOP+1
        ldd     \s12, Z+FK_S12_TOP
        ldd     \s12h, Z+FK_S12_TOP+1
        .endm

; bits 9..24 of r27..r24 (a P_ij, 2^9 2^-32 m^2) pushed, low byte first
        .macro  SO_PUSH_P
        lsr     r27
        ror     r26
        ror     r25
        push    r25
        push    r26
        .endm

; T3's dot product with (x, y) (Z = t): x c123 + y s123, pushed as a P_ij
        .macro  SO_PUSH_P_T3 x, y
        ldd     r20, Z+FK_C123_TOP
        ldd     r21, Z+FK_C123_TOP+1
        movw    r18, \x
        rcall   so_mul
        ldd     r20, Z+FK_S123_TOP
        ldd     r21, Z+FK_S123_TOP+1
        movw    r18, \y
        rcall   so_mac
        SO_PUSH_P
        .endm

; so_mul: r27..r24 = r19:r18 r21:r20; so_mac: r27..r24 += r19:r18 r21:r20 (int16 products,
; modulo 2^32, as ctl_dot_s16's terms); r2 zero, r1:r0 clobbered
so_mul:
        S16_OUTER r18, r19, r20, r21, r24, r26
        rjmp    so_mac_cross
so_mac:
        S16_OUTER_ADD r18, r19, r20, r21, r24, r25, r26, r27, r2
so_mac_cross:
        S16_CROSS r18, r19, r20, r21, r25, r26, r27, r2
        ret

; *Y (4 bytes, Y += 4) = *Y + *Z (Z += 4) + r22:r21:r20 sign-extended (modulo 2^32);
; r3, r10-r13, r24-r27 clobbered
so_add_angle:
        ld      r10, Y
        ldd     r11, Y+1
        ldd     r12, Y+2
        ldd     r13, Y+3
        ld      r24, Z+
        ld      r25, Z+
        ld      r26, Z+
        ld      r27, Z+
        add     r10, r24
        adc     r11, r25
        adc     r12, r26
        adc     r13, r27
        mov     r3, r22         ; the sign byte
        lsl     r3
        sbc     r3, r3
        add     r10, r20
        adc     r11, r21
        adc     r12, r22
        adc     r13, r3
        st      Y+, r10
        st      Y+, r11
        st      Y+, r12
        st      Y+, r13
        ret

; uint8_t ctl_ik_second_order(const ctl_angle_t knot[3] /* r25:r24 */, const ctl_fk_terms_t *t /* r23:r22 */,
;                             const ctl_angle_t now[3] /* r21:r20 */, const ctl_angle_t q[3] /* r19:r18 */,
;                             uint16_t keep /* r17:r16 */, ctl_angle_t x[3] /* r15:r14 */)
        .global ctl_ik_second_order
        .type   ctl_ik_second_order, @function
ctl_ik_second_order:
        ldi     r26, 0          ; libgcc's saves of r2-r17, r28-r29 (as -mcall-prologues), no frame
        ldi     r27, 0
        ldi     r30, lo8(gs(1f))
        ldi     r31, hi8(gs(1f))
        jmp     __prologue_saves__
1:      push    r22             ; t, x, knot (and det): read through Y once the passes are done
        push    r23
        push    r14
        push    r15
        push    r24
        push    r25
        clr     r2              ; zero
        movw    r28, r14        ; Y = x
        movw    r6, r20         ; now, q, knot until the passes (keep stays in r17:r16, MULSU's range)
        movw    r4, r18
        movw    r8, r24
        movw    r30, r22        ; Z = t: T1 = (c1, s1), T2 = (c12, s12), Q16 m (the terms' high halves)
        SO_LINK_TERMS12 r10, r11, r12, r13, r14, r15, r22, r23
        ; ---- det = c1 s12 + s1 (-c12) (-c12 in 16 bits, as the twin's int16): below det_min declines
        movw    r18, r10
        movw    r20, r22
        rcall   so_mul
        movw    r18, r12
        movw    r20, r14
        SO_NEG16 r20, r21, r2
        rcall   so_mac
        ldi     r30, lo8(ctl_so_const + SO_DET_MIN)
        ldi     r31, hi8(ctl_so_const + SO_DET_MIN)
        lpm     r0, Z+          ; (LPM leaves the flags)
        cp      r24, r0
        lpm     r0, Z+
        cpc     r25, r0
        lpm     r0, Z+
        cpc     r26, r0
        lpm     r0, Z
        cpc     r27, r0
        brge    1f
        rjmp    so_decline6
1:      push    r24
        push    r25
        push    r26
        push    r27
        movw    r26, r6         ; X = now
        movw    r30, r8         ; Z = knot
        ; ---- pass 0: l_i = knot_i - now_i, bytes 1, 2 into x[i]; |l_i| >= 2^20 declines
        ldi     r18, 3
        mov     r3, r18
so_pass0:
        ld      r18, Z+
        ld      r19, Z+
        ld      r20, Z+
        ld      r21, Z+
        ld      r22, X+
        ld      r23, X+
        ld      r24, X+
        ld      r25, X+
        sub     r18, r22
        sbc     r19, r23
        sbc     r20, r24
        sbc     r21, r25
        std     Y+1, r19
        std     Y+2, r20
        SO_RANGE_2_20 r20, r21, r2, so_decline10
        adiw    r28, 4
        dec     r3
        brne    so_pass0
        sbiw    r26, 12         ; X = now, Y = x
        sbiw    r28, 12
        ; ---- pass 1: D r5:r4, K r7:r6, L r9:r8, max m r11:r10, max k r13:r12, sum k r15:r14
        movw    r30, r4         ; Z = q
        clr     r4
        clr     r5
        movw    r6, r4
        movw    r8, r4
        movw    r10, r4
        movw    r12, r4
        movw    r14, r4
        ldi     r18, 3
        mov     r3, r18
so_pass1:
        ld      r22, X+         ; now_i
        ld      r23, X+
        ld      r24, X+
        ld      r25, X+
        ld      r18, Z+         ; d = q_i - now_i
        ld      r19, Z+
        ld      r20, Z+
        ld      r21, Z+
        sub     r18, r22
        sbc     r19, r23
        sbc     r20, r24
        sbc     r21, r25
        movw    r24, r20
        SO_RANGE_2_20 r24, r25, r2, so_decline_pass1
        add     r4, r19         ; D += d >> 8 (16 bits)
        adc     r5, r20
        ; k d = d keep / 2^16 rounded down: bytes 2..4 of the 40-bit product of d's three low bytes
        ; (d2 signed: |d| < 2^20 unless T) and keep, into r24:r23:r22
        mul     r19, r17        ; d1 k1 at 2
        movw    r22, r0
        mulsu   r20, r17        ; d2 k1 at 3 (signed)
        add     r23, r0
        mov     r24, r1
        adc     r24, r2
        mul     r18, r16        ; d0 k0: its carry into byte 1
        mov     r21, r1
        mul     r18, r17        ; d0 k1 at 1
        add     r21, r0
        adc     r22, r1
        adc     r23, r2
        adc     r24, r2
        mul     r19, r16        ; d1 k0 at 1
        add     r21, r0
        adc     r22, r1
        adc     r23, r2
        adc     r24, r2
        mulsu   r20, r16        ; d2 k0 at 2 (signed): its sign into byte 4
        sbc     r24, r2
        add     r22, r0
        adc     r23, r1
        adc     r24, r2
        ldd     r18, Y+1        ; L += l >> 8 (pass 0's bytes)
        ldd     r19, Y+2
        add     r8, r18
        adc     r9, r19
        st      Y+, r22         ; x[i] = k d, its top byte the sign
        st      Y+, r23
        st      Y+, r24
        mov     r25, r24
        lsl     r25
        sbc     r25, r25
        st      Y+, r25
        add     r6, r23         ; K += (k d) >> 8
        adc     r7, r24
        SO_RANGE_4096 r5, r24, so_decline_pass1
        SO_RANGE_4096 r9, r24, so_decline_pass1
        ; rho_i = bits 10..25 of K ((D - K) / 2 - L) (no 16-bit overflow with D, L, K in range)
        movw    r18, r4
        sub     r18, r6
        sbc     r19, r7
        asr     r19
        ror     r18
        sub     r18, r8
        sbc     r19, r9
        movw    r20, r6
        muls    r21, r19        ; bytes 2, 3
        movw    r24, r0
        mul     r20, r18        ; the low product's carry into byte 1
        mov     r23, r1
        S16_CROSS r20, r21, r18, r19, r23, r24, r25, r2   ; at 1, signed
        asr     r25
        ror     r24
        ror     r23
        asr     r25
        ror     r24
        ror     r23
        push    r23             ; rho_i
        push    r24
        ; m = |D| + |L| + 4 and k = |K| + 3 (16 bits): their maxima, the sum of k
        movw    r18, r4
        SO_ABS16 r18, r19, r2
        movw    r20, r8
        SO_ABS16 r20, r21, r2
        add     r18, r20
        adc     r19, r21
        subi    r18, 0xfc
        sbci    r19, 0xff
        cp      r10, r18
        cpc     r11, r19
        brsh    1f
        movw    r10, r18
1:      movw    r18, r6
        SO_ABS16 r18, r19, r2
        subi    r18, 0xfd
        sbci    r19, 0xff
        cp      r12, r18
        cpc     r13, r19
        brsh    1f
        movw    r12, r18
1:      add     r14, r18
        adc     r15, r19
        dec     r3
        breq    1f
        rjmp    so_pass1
        ; ---- kw = W12 (k0 + k1) + W3 k2 (k2 still in r19:r18), three bytes: 2^16 or more declines
1:      sub     r14, r18
        sbc     r15, r19
        ldi     r30, lo8(ctl_so_const + SO_W12)
        ldi     r31, hi8(ctl_so_const + SO_W12)
        lpm     r20, Z+
        lpm     r21, Z
        mul     r14, r20
        movw    r22, r0
        mul     r15, r20
        add     r23, r0
        mov     r24, r1
        adc     r24, r2
        mul     r18, r21
        add     r22, r0
        adc     r23, r1
        adc     r24, r2
        mul     r19, r21
        add     r23, r0
        adc     r24, r1
        tst     r24
        breq    1f
        rjmp    so_decline16
        ; m2 = mmax^2 / 2^16 + 1 (16 bits) in r25:r24
1:      mul     r11, r11
        movw    r24, r0
        mul     r10, r10
        mov     r20, r1
        mul     r10, r11
        add     r20, r0
        adc     r24, r1
        adc     r25, r2
        add     r20, r0
        adc     r24, r1
        adc     r25, r2
        adiw    r24, 1
        ; S = kw m2 (the bound's first part) in r9..r6
        mul     r23, r25
        movw    r8, r0
        mul     r22, r24
        movw    r6, r0
        mul     r23, r24
        add     r7, r0
        adc     r8, r1
        adc     r9, r2
        mul     r22, r25
        add     r7, r0
        adc     r8, r1
        adc     r9, r2
        ; ---- the frame: Y+1 rho2 (high, low), +3 rho1, +5 rho0, +7 det (high first), +11 knot,
        ;      +13 x, +15 t
        in      r28, SO_SPL
        in      r29, SO_SPH
        ; ---- P12 = T1 . T2, P13 = T1 . T3, P23 = T2 . T3, each bits 9..24 of its sum, to the stack
        ldd     r30, Y+16
        ldd     r31, Y+15
        SO_LINK_TERMS12 r10, r11, r4, r5, r14, r15, r22, r23
        movw    r18, r10
        movw    r20, r14
        rcall   so_mul
        movw    r18, r4
        movw    r20, r22
        rcall   so_mac
        SO_PUSH_P               ; P12
        SO_PUSH_P_T3 r10, r4    ; P13
        SO_PUSH_P_T3 r14, r22   ; P23
        ; ---- the numerators: a = rho2 (-P23) + rho0 (-P12) + rho1 (-A2^2),
        ;      b = rho2 P13 + rho1 P12 + rho0 A1^2 (coefficients negated in 16 bits, as the twin's)
        pop     r21             ; P23
        pop     r20
        SO_NEG16 r20, r21, r2
        ldd     r19, Y+1        ; rho2
        ldd     r18, Y+2
        rcall   so_mul
        pop     r11             ; P13
        pop     r10
        pop     r23             ; P12
        pop     r22
        movw    r20, r22
        SO_NEG16 r20, r21, r2
        ldd     r19, Y+5        ; rho0
        ldd     r18, Y+6
        rcall   so_mac
        ldi     r30, lo8(ctl_so_const + SO_MINUS_A2SQ)
        ldi     r31, hi8(ctl_so_const + SO_MINUS_A2SQ)
        lpm     r20, Z+         ; -A2^2
        lpm     r21, Z+
        ldd     r19, Y+3        ; rho1
        ldd     r18, Y+4
        rcall   so_mac
        movw    r14, r24        ; a aside in r5:r4:r15:r14
        movw    r4, r26
        movw    r20, r10        ; b: P13 rho2
        ldd     r19, Y+1
        ldd     r18, Y+2
        rcall   so_mul
        movw    r20, r22        ; P12 rho1
        ldd     r19, Y+3
        ldd     r18, Y+4
        rcall   so_mac
        lpm     r20, Z+         ; A1^2 rho0
        lpm     r21, Z+
        ldd     r19, Y+5
        ldd     r18, Y+6
        rcall   so_mac
        ; ---- det: dn = det / 2^9 (16 bits) for 1/det; R = det - S in r17:r16:r11:r10, below 0 declines
        ldd     r17, Y+7
        ldd     r16, Y+8
        ldd     r11, Y+9
        ldd     r10, Y+10
        mov     r20, r11
        mov     r21, r16
        mov     r3, r17
        lsr     r3
        ror     r21
        ror     r20
        sub     r10, r6
        sbc     r11, r7
        sbc     r16, r8
        sbc     r17, r9
        brpl    1f
        rjmp    so_decline16
        ; rec = num / dn: ctl_div_q16's 16 steps (q's bits enter n's low half as n's own leave it)
1:      lpm     r22, Z+         ; num
        lpm     r23, Z+
        lpm     r6, Z+
        lpm     r7, Z+
        ldi     r18, 8          ; two steps a pass
2:      lsl     r22
        rol     r23
        rol     r6
        rol     r7
        cp      r6, r20
        cpc     r7, r21
        brlo    3f
        sub     r6, r20
        sbc     r7, r21
        ori     r22, 1
3:      lsl     r22
        rol     r23
        rol     r6
        rol     r7
        cp      r6, r20
        cpc     r7, r21
        brlo    4f
        sub     r6, r20
        sbc     r7, r21
        ori     r22, 1
4:      dec     r18
        brne    2b
        ; ---- E: b = ctl_mul_s32_u16(b_num, rec) / 2^8 into r3:r7:r6, a likewise into r4:r15:r14
        movw    r8, r22         ; rec
        movw    r20, r22
        movw    r22, r24
        movw    r24, r26
        call    ctl_mul_s32_u16
        mov     r6, r23
        mov     r7, r24
        mov     r3, r25
        movw    r20, r8
        movw    r22, r14
        movw    r24, r4
        call    ctl_mul_s32_u16
        mov     r14, r23
        mov     r15, r24
        mov     r4, r25
        mov     r8, r3
        ; |a|, |b| below 2^16, else decline; e1 = bits 8..15 of |a| | |b|
        mov     r18, r23
        mov     r19, r24
        mov     r20, r25
        sbrs    r25, 7
        rjmp    1f
        clr     r18
        clr     r19
        clr     r20
        sub     r18, r14
        sbc     r19, r15
        sbc     r20, r4
1:      mov     r21, r6
        mov     r26, r7
        mov     r27, r8
        sbrs    r8, 7
        rjmp    1f
        clr     r21
        clr     r26
        clr     r27
        sub     r21, r6
        sbc     r26, r7
        sbc     r27, r8
1:      or      r20, r27
        breq    1f
        rjmp    so_decline16
1:      or      r19, r26
        ; we = ((e1 + 1) WE) / 2^8 + 1 (16 bits), (e1 + 1) WE = e1 WE + WE
        ldi     r30, lo8(ctl_so_const + SO_WE)
        ldi     r31, hi8(ctl_so_const + SO_WE)
        lpm     r22, Z+         ; WE
        lpm     r23, Z
        mul     r19, r22
        movw    r20, r0
        mul     r19, r23
        add     r21, r0
        mov     r18, r1
        adc     r18, r2
        add     r20, r22
        adc     r21, r23
        adc     r18, r2
        mov     r24, r21
        mov     r25, r18
        adiw    r24, 1
        ; the bound: max k we > R declines
        mul     r13, r25
        movw    r26, r0
        mul     r12, r24
        movw    r20, r0
        mul     r13, r24
        add     r21, r0
        adc     r26, r1
        adc     r27, r2
        mul     r12, r25
        add     r21, r0
        adc     r26, r1
        adc     r27, r2
        cp      r10, r20
        cpc     r11, r21
        cpc     r16, r26
        cpc     r17, r27
        brsh    1f
        rjmp    so_decline16
        ; ---- accepted: x_i = knot_i + k d_i + (a, b - a, -b)
1:      ldd     r30, Y+12       ; Z = knot, Y = x
        ldd     r31, Y+11
        ldd     r0, Y+14
        ldd     r29, Y+13
        mov     r28, r0
        mov     r20, r14        ; a
        mov     r21, r15
        mov     r22, r4
        rcall   so_add_angle
        mov     r20, r6         ; b - a
        mov     r21, r7
        mov     r22, r8
        sub     r20, r14
        sbc     r21, r15
        sbc     r22, r4
        rcall   so_add_angle
        clr     r20             ; -b
        clr     r21
        clr     r22
        sub     r20, r6
        sbc     r21, r7
        sbc     r22, r8
        rcall   so_add_angle
        ldi     r24, 16         ; t, x, knot, det, rho0..2
        clr     r25
        rjmp    so_exit
so_decline_pass1:               ; t, x, knot, det and the rho pushed so far, 2 (3 - r3)
        ldi     r24, 16
        sub     r24, r3
        sub     r24, r3
        rjmp    so_decline
so_decline6:
        ldi     r24, 6          ; t, x, knot
        rjmp    so_decline
so_decline10:
        ldi     r24, 10         ; t, x, knot, det
        rjmp    so_decline
so_decline16:
        ldi     r24, 16
so_decline:
        ldi     r25, 1
so_exit:                        ; r24 bytes above the saved registers, r25 the return value
        in      r28, SO_SPL
        in      r29, SO_SPH
        add     r28, r24
        adc     r29, r2
        mov     r24, r25
        clr     r1              ; Y = the stack pointer after the saves
        ldi     r30, 18
        jmp     __epilogue_restores__
        .size   ctl_ik_second_order, .-ctl_ik_second_order
