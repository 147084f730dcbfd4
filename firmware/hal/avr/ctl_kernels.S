; The control step's arithmetic kernels in AVR assembly (declared in control/ctl_kernels.h,
; portable C twins in control/ctl_kernels.c: the same bits for every input).
; avr-gcc ABI: arguments from r25:r24 down, results in r25..r22; r18-r27, r30-r31 free to
; use, r1 zero on return, r2-r17 and r28-r29 saved (pushed where a kernel uses them).
; MULS takes r16-r31, MULSU and FMUL r16-r23: the operands are moved there first.

#include "control/model_tables.h" /* the model tables' grid (numbers only) */
#include "control/integral.h"     /* the integral's clamp (numbers only) */
#include "control/ctl_kernels.h"  /* the pressure loop's struct offsets (numbers only) */
#include "hal/avr/ctl_asm.h"       /* S16_MUL, S16_MAC, NEG32, PUSH_REGS, POP_REGS */
/* ctl_pressures_fx's frame and its k's trig (asserted in control/model.c); the I/O addresses
 * of the stack pointer and the status register */
#define FX_TERMS_SIZE 54        /* sizeof(ctl_model_fx_terms_t) */
#define CONFIG_TRIG_OFFSET 12   /* offsetof(ctl_config_fx_t, s2) */
#define SP_L_IO 0x3d
#define SP_H_IO 0x3e
#define SREG_IO 0x3f
#if CTL_TABLE_STEP_SHIFT != 17 || CTL_TABLE_ROWS >= 256
#error "ctl_lerp_row_at takes a row as 2^17 angle units and a row index as one byte"
#endif

        .section .text.ctl_kernels, "ax", @progbits

; int32_t ctl_mul_s16_s16(int16_t a /* r25:r24 */, int16_t b /* r23:r22 */)
; a b = aH bH 2^16 + (aH bL + bH aL) 2^8 + aL bL, the cross terms signed x unsigned:
; MULSU's carry is the sign of its product, SBC folds the sign extension into the top byte.
        .global ctl_mul_s16_s16
        .type   ctl_mul_s16_s16, @function
ctl_mul_s16_s16:
        movw    r20, r24        ; a -> r21:r20 (MULSU's range)
        clr     r19             ; zero
        S16_MUL r20, r21, r22, r23, r30, r31, r26, r27, r19 ; a b in r27 r26 r31 r30
        clr     r1
        movw    r22, r30
        movw    r24, r26
        ret
        .size   ctl_mul_s16_s16, .-ctl_mul_s16_s16

; int32_t ctl_dot_s16(const int16_t *a /* r25:r24 */, const int16_t *b /* r23:r22 */, uint8_t n /* r20 */)
; sum a_i b_i modulo 2^32, each product as in ctl_mul_s16_s16 added into the sum in place:
; X walks a, Z walks b, the sum in r25..r22, r16 counts, r17 is zero.
        .global ctl_dot_s16
        .type   ctl_dot_s16, @function
ctl_dot_s16:
        push    r16
        push    r17
        movw    r26, r24        ; X = a
        movw    r30, r22        ; Z = b
        mov     r16, r20
        clr     r17
        clr     r22
        clr     r23
        movw    r24, r22
        tst     r16
        breq    2f
1:      ld      r18, X+         ; aL, aH
        ld      r19, X+
        ld      r20, Z+         ; bL, bH
        ld      r21, Z+
        S16_MAC r18, r19, r20, r21, r22, r23, r24, r25, r17
        dec     r16
        brne    1b
2:      clr     r1
        pop     r17
        pop     r16
        ret
        .size   ctl_dot_s16, .-ctl_dot_s16

; int32_t ctl_mul_s16_u16(int16_t a /* r25:r24 */, uint16_t b /* r23:r22 */)
        .global ctl_mul_s16_u16
        .type   ctl_mul_s16_u16, @function
ctl_mul_s16_u16:
        movw    r20, r24
        clr     r19
        mulsu   r21, r23        ; aH (signed) bH -> bytes 2, 3
        movw    r26, r0
        mul     r20, r22        ; aL bL
        movw    r30, r0
        mulsu   r21, r22        ; aH bL at byte 1, signed
        sbc     r27, r19
        add     r31, r0
        adc     r26, r1
        adc     r27, r19
        mul     r20, r23        ; aL bH at byte 1, unsigned
        add     r31, r0
        adc     r26, r1
        adc     r27, r19
        clr     r1
        movw    r22, r30
        movw    r24, r26
        ret
        .size   ctl_mul_s16_u16, .-ctl_mul_s16_u16

; uint32_t ctl_mul_u16_u16(uint16_t a /* r25:r24 */, uint16_t b /* r23:r22 */)
        .global ctl_mul_u16_u16
        .type   ctl_mul_u16_u16, @function
ctl_mul_u16_u16:
        clr     r19
        mul     r25, r23        ; aH bH
        movw    r26, r0
        mul     r24, r22        ; aL bL
        movw    r30, r0
        mul     r25, r22        ; aH bL at byte 1
        add     r31, r0
        adc     r26, r1
        adc     r27, r19
        mul     r24, r23        ; aL bH at byte 1
        add     r31, r0
        adc     r26, r1
        adc     r27, r19
        clr     r1
        movw    r22, r30
        movw    r24, r26
        ret
        .size   ctl_mul_u16_u16, .-ctl_mul_u16_u16

; Bytes 2..5 of the 48-bit product a3..a0 (a3 signed, in MULSU's range r16-r23) times b1:b0
; (unsigned, r16-r23) into x5..x2 (x2:x3 and x4:x5 register pairs), x1 byte 1's scratch, z zero;
; r1:r0 clobbered (r1 not cleared).
        .macro  MUL_S32_U16 a0, a1, a2, a3, b0, b1, x1, x2, x3, x4, x5, z
        mul     \a0, \b0      ; a0 b0 at 0: only its high byte matters
        mov     \x1, r1
        mul     \a1, \b1      ; a1 b1 at 2
        movw    \x2, r0
        mul     \a0, \b1      ; a0 b1 at 1
        add     \x1, r0
        adc     \x2, r1
        adc     \x3, \z       ; no carry out: hi(a1 b1) <= 0xfe
        mulsu   \a3, \b1      ; a3 (signed) b1 at 4: bytes 4, 5
        movw    \x4, r0
        mul     \a1, \b0      ; a1 b0 at 1
        add     \x1, r0
        adc     \x2, r1
        adc     \x3, \z
        adc     \x4, \z
        adc     \x5, \z
        mul     \a2, \b0      ; a2 b0 at 2
        add     \x2, r0
        adc     \x3, r1
        adc     \x4, \z
        adc     \x5, \z
        mul     \a2, \b1      ; a2 b1 at 3
        add     \x3, r0
        adc     \x4, r1
        adc     \x5, \z
        mulsu   \a3, \b0      ; a3 (signed) b0 at 3
        sbc     \x5, \z       ; its sign extension into byte 5
        add     \x3, r0
        adc     \x4, r1
        adc     \x5, \z
        .endm

; int32_t ctl_mul_s32_u16(int32_t a /* r25..r22 */, uint16_t b /* r21:r20 */)
; Accumulator: byte 1 r18, 2 r26, 3 r27, 4 r30, 5 r31; a3 moves to r19 (MULSU's range), r25
; is then the zero.
        .global ctl_mul_s32_u16
        .type   ctl_mul_s32_u16, @function
ctl_mul_s32_u16:
        mov     r19, r25
        clr     r25
        MUL_S32_U16 r22, r23, r24, r19, r20, r21, r18, r26, r27, r30, r31, r25
        clr     r1
        movw    r22, r26
        movw    r24, r30
        ret
        .size   ctl_mul_s32_u16, .-ctl_mul_s32_u16

; Q31 v (r21..r18) to Q15 in r21:r20: (v + 2^15) / 2^16, 32767 when v >= 0x7fff8000
        .macro  SIN_TO_Q15
        subi    r19, 0x80       ; + 0x8000
        sbci    r20, 0xff
        sbci    r21, 0xff
        sbrs    r21, 7
        rjmp    .+4
        ldi     r20, 0xff
        ldi     r21, 0x7f
        .endm

; *X = r21:r20, negated when bit \bit of \reg is set (r1 zero)
        .macro  STORE_Q15 reg, bit
        sbrs    \reg, \bit
        rjmp    1f
        neg     r21
        neg     r20
        sbc     r21, r1
1:      st      X+, r20
        st      X, r21
        .endm

; void ctl_sincos_q15(ctl_angle_t a /* r25..r22 */, int16_t *s /* r21:r20 */, int16_t *c /* r19:r18 */)
; The table angle's top byte holds the quadrant (bits 0, 1), the next the sample k, the low
; 16 bits the fraction. First quadrant: sb = v[k] + d[k] f / 2^8, cb = v[256 - k] -
; d[255 - k] f / 2^8 (Q31, ctl_sin_tab rows of 6 bytes: v then d); each to Q15 rounded
; (saturated at 32767), then placed by the quadrant: an odd quadrant swaps the outputs, sb is
; negated in quadrants 1 and 2, cb in 2 and 3.
        .global ctl_sincos_q15
        .type   ctl_sincos_q15, @function
ctl_sincos_q15:
        push    r16
        push    r17
        push    r28
        push    r29
        movw    r26, r20        ; X = s
        movw    r28, r18        ; Y = c
        sbrs    r25, 0
        rjmp    1f
        movw    r26, r18        ; odd quadrant: sb goes to c, cb to s
        movw    r28, r20
1:      ldi     r16, 6          ; Z = row k
        mul     r24, r16
        movw    r30, r0
        subi    r30, lo8(-(ctl_sin_tab))
        sbci    r31, hi8(-(ctl_sin_tab))
        lpm     r18, Z+         ; v
        lpm     r19, Z+
        lpm     r20, Z+
        lpm     r21, Z+
        lpm     r16, Z+         ; d
        lpm     r17, Z
        ; v += d f / 2^8, floor (clr keeps the carry)
        mul     r16, r22
        add     r18, r1
        clr     r1
        adc     r19, r1
        adc     r20, r1
        adc     r21, r1
        mul     r17, r22
        add     r18, r0
        adc     r19, r1
        clr     r1
        adc     r20, r1
        adc     r21, r1
        mul     r16, r23
        add     r18, r0
        adc     r19, r1
        clr     r1
        adc     r20, r1
        adc     r21, r1
        mul     r17, r23
        add     r19, r0
        adc     r20, r1
        clr     r1
        adc     r21, r1
        SIN_TO_Q15
        mov     r16, r25        ; negate in quadrants 1, 2: bit 0 xor bit 1
        lsr     r16
        eor     r16, r25
        STORE_Q15 r16, 0
        com     r24             ; 255 - k: its d, then the v of row 256 - k
        ldi     r16, 6
        mul     r24, r16
        movw    r30, r0
        subi    r30, lo8(-(ctl_sin_tab + 4))
        sbci    r31, hi8(-(ctl_sin_tab + 4))
        lpm     r16, Z+         ; d[255 - k]
        lpm     r17, Z+
        lpm     r18, Z+         ; v[256 - k]
        lpm     r19, Z+
        lpm     r20, Z+
        lpm     r21, Z
        ; v -= d f / 2^8
        mul     r16, r22
        sub     r18, r1
        clr     r1
        sbc     r19, r1
        sbc     r20, r1
        sbc     r21, r1
        mul     r17, r22
        sub     r18, r0
        sbc     r19, r1
        clr     r1
        sbc     r20, r1
        sbc     r21, r1
        mul     r16, r23
        sub     r18, r0
        sbc     r19, r1
        clr     r1
        sbc     r20, r1
        sbc     r21, r1
        mul     r17, r23
        sub     r19, r0
        sbc     r20, r1
        clr     r1
        sbc     r21, r1
        SIN_TO_Q15
        movw    r26, r28
        STORE_Q15 r25, 1        ; negated in quadrants 2, 3
        clr     r1
        pop     r29
        pop     r28
        pop     r17
        pop     r16
        ret
        .size   ctl_sincos_q15, .-ctl_sincos_q15

; int32_t ctl_lerp_row(const __flash int16_t *row /* r25:r24 */, uint16_t f /* r23:r22 */,
;                      int16_t *out /* r21:r20 */, uint8_t pairs /* r18 */)
; int32_t ctl_lerp_row_at(const __flash int16_t *table /* r25:r24 */, ctl_angle_t a /* r23..r20 */,
;                         int16_t *out /* r19:r18 */, uint8_t pairs /* r16 */)
; u = a + the rows below q = 0 (2^17 angle units each); u < 0: row 0, fraction 0; u / 2^16 at
; 2 CTL_TABLE_ROWS or more: the last row at fraction 0xffff; else row u / 2^17, fraction the
; 16 bits below it. Then ctl_lerp_row on table + row (4 pairs + 4) bytes (falling into it).
        .global ctl_lerp_row_at
        .type   ctl_lerp_row_at, @function
ctl_lerp_row_at:
        subi    r22, lo8(-(-CTL_TABLE_Q0_STEPS << (CTL_TABLE_STEP_SHIFT - 16)))
        sbci    r23, hi8(-(-CTL_TABLE_Q0_STEPS << (CTL_TABLE_STEP_SHIFT - 16)))
        brmi    2f
        cpi     r22, lo8(2 * CTL_TABLE_ROWS)
        ldi     r26, hi8(2 * CTL_TABLE_ROWS)
        cpc     r23, r26
        brsh    3f
        mov     r26, r20        ; fraction: bits 1..16 of u
        mov     r27, r21
        lsr     r23             ; row: bits 17.. (below 2 CTL_TABLE_ROWS / 2)
        ror     r22
        ror     r27
        ror     r26
        rjmp    4f
2:      clr     r22             ; below the table
        clr     r26
        clr     r27
        rjmp    4f
3:      ldi     r22, CTL_TABLE_ROWS - 1   ; above it
        ldi     r26, 0xff
        ldi     r27, 0xff
4:      mov     r21, r16        ; row bytes: 4 (pairs + 1)
        inc     r21
        lsl     r21
        lsl     r21
        mul     r22, r21
        add     r24, r0
        adc     r25, r1
        clr     r1
        movw    r22, r26        ; ctl_lerp_row(row, f, out, pairs)
        movw    r20, r18
        mov     r18, r16
        ; falls into ctl_lerp_row (the next kernel)
        .size   ctl_lerp_row_at, .-ctl_lerp_row_at

; A model-table row: `pairs` (value, step) int16 pairs, then an int32 value whose step is the
; same field of the next row (4 pairs + 4 bytes on). out[i] = v + (d f + 2^23) / 2^24
; (floor), returns t0 + ((int16)((t1 - t0) / 2^8) f) / 2^8 (floor).
        .global ctl_lerp_row
        .type   ctl_lerp_row, @function
ctl_lerp_row:
        push    r14
        push    r15
        push    r16
        push    r17
        clr     r14             ; zero
        movw    r26, r20        ; X = out
        movw    r30, r24        ; Z = row
        mov     r15, r18
        lsl     r15
        lsl     r15             ; 4 pairs: the bytes from the first pair to t0
        mov     r24, r18        ; count
        tst     r24
        breq    2f
1:      lpm     r18, Z+         ; v
        lpm     r19, Z+
        lpm     r20, Z+         ; d
        lpm     r21, Z+
        mul     r20, r22        ; dL fL: its high byte at byte 1
        mov     r25, r1
        mulsu   r21, r23        ; dH fH (signed) at byte 2
        movw    r16, r0
        mulsu   r21, r22        ; dH fL (signed) at byte 1
        sbc     r17, r14
        add     r25, r0
        adc     r16, r1
        adc     r17, r14
        mul     r20, r23        ; dL fH at byte 1
        add     r25, r0
        adc     r16, r1
        adc     r17, r14
        subi    r16, 0x80       ; + 2^23
        sbci    r17, 0xff
        add     r18, r17        ; v + the top byte, signed
        adc     r19, r14
        sbrc    r17, 7
        dec     r19
        st      X+, r18
        st      X+, r19
        dec     r24
        brne    1b
2:      lpm     r16, Z+         ; t0
        lpm     r17, Z+
        lpm     r18, Z+
        lpm     r19, Z+
        add     r30, r15        ; the next row's t
        adc     r31, r14
        lpm     r20, Z+
        lpm     r21, Z+
        lpm     r24, Z+
        sub     r20, r16        ; (t1 - t0) / 2^8 as int16: bytes 1, 2
        sbc     r21, r17
        sbc     r24, r18
        mov     r20, r24        ; D = r20:r21 (high:low), high in MULSU's range
        rcall   lerp32_add
        clr     r1
        movw    r22, r16
        movw    r24, r18
        pop     r17
        pop     r16
        pop     r15
        pop     r14
        ret

; A (r19..r16) += (D f) / 2^8, floor: D = r20 (high, signed) : r21 (low), f = r23:r22,
; r14 zero; the signed partial products' sign extension by SBC after MULSU
lerp32_add:
        mul     r21, r22        ; DL fL: its high byte at byte 0
        add     r16, r1
        adc     r17, r14
        adc     r18, r14
        adc     r19, r14
        mulsu   r20, r22        ; DH fL (signed) at byte 0
        sbc     r18, r14
        sbc     r19, r14
        add     r16, r0
        adc     r17, r1
        adc     r18, r14
        adc     r19, r14
        mul     r21, r23        ; DL fH at byte 0
        add     r16, r0
        adc     r17, r1
        adc     r18, r14
        adc     r19, r14
        mulsu   r20, r23        ; DH fH (signed) at byte 1
        sbc     r19, r14
        add     r17, r0
        adc     r18, r1
        adc     r19, r14
        ret

; A -= (D f) / 2^8, floor (the same products subtracted; a negative one adds its sign
; extension back)
lerp32_sub:
        mul     r21, r22
        sub     r16, r1
        sbc     r17, r14
        sbc     r18, r14
        sbc     r19, r14
        mulsu   r20, r22
        adc     r18, r14
        adc     r19, r14
        sub     r16, r0
        sbc     r17, r1
        sbc     r18, r14
        sbc     r19, r14
        mul     r21, r23
        sub     r16, r0
        sbc     r17, r1
        sbc     r18, r14
        sbc     r19, r14
        mulsu   r20, r23
        adc     r19, r14
        sub     r17, r0
        sbc     r18, r1
        sbc     r19, r14
        ret
        .size   ctl_lerp_row, .-ctl_lerp_row

; *X = r19..r16, negated when bit \bit of \reg is set
        .macro  STORE32_X reg, bit
        sbrs    \reg, \bit
        rjmp    1f
        NEG32 r19, r18, r17, r16
1:      st      X+, r16
        st      X+, r17
        st      X+, r18
        st      X, r19
        .endm

; void ctl_link_sincos(uint8_t link /* r24 */, ctl_angle_t a /* r23..r20 */,
;                      int32_t *s /* r19:r18 */, int32_t *c /* r17:r16 */)
; Table link of ctl_link_tab (257 int32 samples each); first quadrant sb = lerp of samples
; k, k + 1; cb = v[256 - k] - the step from v[255 - k]; placed by the quadrant as in
; ctl_sincos_q15 (32-bit negations). The body saves nothing (ctl_fk_terms calls it three times
; under one save); it leaves r2-r11 alone.
        .global ctl_link_sincos
        .type   ctl_link_sincos, @function
        .macro  LINK_SAVE
        PUSH_REGS r12, r13, r14, r15, r16, r17, r28, r29
        .endm
        .macro  LINK_RESTORE
        POP_REGS r12, r13, r14, r15, r16, r17, r28, r29
        .endm
ctl_link_sincos:
        LINK_SAVE
        rcall   link_sincos_body
        LINK_RESTORE
        ret

link_sincos_body:
        clr     r14             ; zero
        movw    r26, r18        ; X = s
        movw    r28, r16        ; Y = c
        sbrs    r23, 0
        rjmp    1f
        movw    r26, r16        ; odd quadrant: sb to c, cb to s
        movw    r28, r18
1:      mov     r15, r23        ; quadrant
        mov     r25, r22        ; k
        movw    r22, r20        ; f
        ldi     r18, 4          ; the table: ctl_link_tab + link 0x404
        mul     r24, r18
        mov     r12, r0
        mov     r13, r0
        ldi     r18, lo8(ctl_link_tab)
        add     r12, r18
        ldi     r18, hi8(ctl_link_tab)
        adc     r13, r18
        ldi     r18, 4          ; Z = sample k
        mul     r25, r18
        movw    r30, r12
        add     r30, r0
        adc     r31, r1
        lpm     r16, Z+         ; v[k]
        lpm     r17, Z+
        lpm     r18, Z+
        lpm     r19, Z+
        lpm     r24, Z+         ; v[k + 1], its low three bytes
        lpm     r21, Z+
        lpm     r20, Z
        sub     r24, r16        ; D = (v[k + 1] - v[k]) / 2^8, int16
        sbc     r21, r17
        sbc     r20, r18
        rcall   lerp32_add
        mov     r24, r15        ; negate in quadrants 1, 2
        lsr     r24
        eor     r24, r15
        STORE32_X r24, 0
        com     r25             ; Z = sample 255 - k
        ldi     r18, 4
        mul     r25, r18
        movw    r30, r12
        add     r30, r0
        adc     r31, r1
        lpm     r24, Z+         ; v[255 - k], its low three bytes
        lpm     r21, Z+
        lpm     r20, Z+
        lpm     r0, Z+
        lpm     r16, Z+         ; v[256 - k]
        lpm     r17, Z+
        lpm     r18, Z+
        lpm     r19, Z
        sub     r24, r16        ; v[255 - k] - v[256 - k], then negated: D = (up - down) / 2^8
        sbc     r21, r17
        sbc     r20, r18
        com     r20
        com     r21
        neg     r24
        sbci    r21, 0xff
        sbci    r20, 0xff
        rcall   lerp32_sub
        movw    r26, r28
        STORE32_X r15, 1        ; negated in quadrants 2, 3
        clr     r1
        ret
        .size   ctl_link_sincos, .-ctl_link_sincos

; void ctl_fk_terms(const ctl_angle_t q[3] /* r25:r24 */, ctl_fk_terms_t *t /* r23:r22 */):
; a12 = q1 + q2, a123 = a12 + q3 (modulo 2^32), then the three links' terms (c, s) by
; ctl_link_sincos's body under one save of its registers, as the C twin (control/ctl_kernels.c).
; t: c1 s1 c12 s12 c123 s123 a12 a123, int32 each (asserted there).
        .macro  FK_LINK link, angle, cos
        movw    r30, r10
        ldd     r20, Z+\angle
        ldd     r21, Z+\angle+1
        ldd     r22, Z+\angle+2
        ldd     r23, Z+\angle+3
        FK_LINK0 \link, \cos
        .endm
        .macro  FK_LINK0 link, cos
        ldi     r24, \link
        movw    r16, r10        ; c = t + cos, s = t + cos + 4
        subi    r16, lo8(-(\cos))
        sbci    r17, hi8(-(\cos))
        movw    r18, r10
        subi    r18, lo8(-(\cos + 4))
        sbci    r19, hi8(-(\cos + 4))
        rcall   link_sincos_body
        .endm
        .global ctl_fk_terms
        .type   ctl_fk_terms, @function
ctl_fk_terms:
        push    r10
        push    r11
        LINK_SAVE
        movw    r10, r22        ; t
        movw    r26, r24        ; X = q
        ld      r20, X+         ; q1: link 0's angle, in place for its call
        ld      r21, X+
        ld      r22, X+
        ld      r23, X+
        ld      r16, X+         ; a12 = q1 + q2
        ld      r17, X+
        ld      r18, X+
        ld      r19, X+
        add     r16, r20
        adc     r17, r21
        adc     r18, r22
        adc     r19, r23
        movw    r30, r10
        std     Z+24, r16
        std     Z+25, r17
        std     Z+26, r18
        std     Z+27, r19
        ld      r24, X+         ; a123 = a12 + q3 (LD leaves the carry)
        add     r16, r24
        ld      r24, X+
        adc     r17, r24
        ld      r24, X+
        adc     r18, r24
        ld      r24, X
        adc     r19, r24
        std     Z+28, r16
        std     Z+29, r17
        std     Z+30, r18
        std     Z+31, r19
        FK_LINK0 0, 0
        FK_LINK 1, 24, 8
        FK_LINK 2, 28, 16
        LINK_RESTORE
        pop     r11
        pop     r10
        ret
        .size   ctl_fk_terms, .-ctl_fk_terms

; f = 2^t for t in 0..7, from t's three bits (bit 2 as a nibble swap): no shift loop
        .macro  POW2 t, f
        ldi     \f, 1
        sbrc    \t, 1
        ldi     \f, 4
        sbrc    \t, 0
        lsl     \f
        sbrc    \t, 2
        swap    \f
        .endm

; int32_t ctl_angle(float x /* r25..r22 */): (int32_t)(x * 10680707.0f), the float product
; rounded to nearest even as IEEE-754 rounds it, then truncated toward zero; 0 for |x| >= 100
; and NaN (as in control/ctl_kernels.c). 10680707 = 0xa2f983 = 2^25 / pi per rad, as a float.
; The 24 x 24-bit product P of the mantissas (in [2^46, 2^48)) in r26 r27 r20 r21 r30 r31
; (K a byte at a time in r19: no register to save); its top 24 bits R (after one left shift
; when bit 47 is clear) rounded on the 24 below, then R 2^sh (sh = exponent - 126, - 127
; after the shift) as R 2^t / 2^8k with t = sh mod 8: whole bytes dropped, then three MULs by
; 2^t instead of a bit loop; the sign in T. Only r18-r27, r30, r31 change, and T on return
; is set for Inf and NaN alone (ctl_angles3 reads it; a C caller does not).
        .global ctl_angle
        .type   ctl_angle, @function
ctl_angle:
        mov     r18, r25
        andi    r18, 0x7f
        cpi     r24, 0xc8       ; |x| >= 100 (0x42c80000), NaN, Inf: 0
        ldi     r19, 0x42
        cpc     r18, r19
        brsh    ang_big
        bst     r25, 7          ; T = sign
        lsl     r24             ; C = the exponent's low bit
        rol     r25             ; r25 = biased exponent
        cpi     r25, 127 - 30   ; |x| < 2^-30: |x K| < 0.01
        brsh    ang_product
ang_finite_zero:
        clt
ang_zero:
        clr     r22
        clr     r23
        movw    r24, r22
        ret
ang_big:
        cpi     r24, 0x80       ; the exponent all ones (0x7f80 and up): Inf, NaN
        ldi     r19, 0x7f
        cpc     r18, r19
        brlo    ang_finite_zero
        set
        rjmp    ang_zero
ang_product:
        sec
        ror     r24             ; the mantissa's implicit one: m = r24 r23 r22
        subi    r25, 126        ; sh
        clr     r18             ; zero
        ldi     r19, 0xa2       ; k2
        mul     r24, r19        ; m2 k2 at 4
        movw    r30, r0
        mul     r22, r19        ; m0 k2 at 2
        movw    r20, r0
        mul     r23, r19        ; m1 k2 at 3
        add     r21, r0
        adc     r30, r1
        adc     r31, r18
        ldi     r19, 0x83       ; k0
        mul     r22, r19        ; m0 k0 at 0
        movw    r26, r0
        mul     r24, r19        ; m2 k0 at 2
        add     r20, r0
        adc     r21, r1
        adc     r30, r18
        adc     r31, r18
        mul     r23, r19        ; m1 k0 at 1
        add     r27, r0
        adc     r20, r1
        adc     r21, r18
        adc     r30, r18
        adc     r31, r18
        ldi     r19, 0xf9       ; k1
        mul     r22, r19        ; m0 k1 at 1
        add     r27, r0
        adc     r20, r1
        adc     r21, r18
        adc     r30, r18
        adc     r31, r18
        mul     r23, r19        ; m1 k1 at 2
        add     r20, r0
        adc     r21, r1
        adc     r30, r18
        adc     r31, r18
        mul     r24, r19        ; m2 k1 at 3
        add     r21, r0
        adc     r30, r1
        adc     r31, r18
        sbrc    r31, 7
        rjmp    1f
        lsl     r27             ; bit 47 clear: one more bit of the product (r26 only counts
        rol     r20             ; as sticky bits below the rounding bit: not shifted)
        rol     r21
        rol     r30
        rol     r31
        dec     r25
1:      sbrs    r20, 7          ; R = r31 r30 r21; round up: the bits below > half (a tie
        rjmp    2f              ; needs M = 3 2^22, and its R is even: R odd never ties)
        andi    r20, 0x7f
        or      r20, r27
        or      r20, r26
        breq    2f
        subi    r21, 0xff       ; R + 1
        sbci    r30, 0xff
        sbci    r31, 0xff
        brcs    2f
        ldi     r31, 0x80       ; R + 1 = 2^24: 2^23, one more shift
        inc     r25
2:      cpi     r25, lo8(-8)    ; sh in [-30, 6]: below -8, whole bytes first
        brge    3f
4:      mov     r21, r30
        mov     r30, r31
        clr     r31
        subi    r25, lo8(-8)
        cpi     r25, lo8(-8)
        brlt    4b
3:      mov     r18, r25        ; t = sh mod 8, f = 2^t
        andi    r18, 7
        POW2    r18, r19
        tst     r25
        brpl    5f
        mul     r21, r19        ; sh in [-8, -1]: (R 2^t) / 2^8
        mov     r22, r1
        mul     r30, r19
        or      r22, r0
        mov     r23, r1
        mul     r31, r19
        or      r23, r0
        mov     r24, r1
        clr     r25
        rjmp    6f
5:      mul     r21, r19        ; sh in [0, 6]: R 2^t
        movw    r22, r0
        mul     r30, r19
        or      r23, r0
        mov     r24, r1
        mul     r31, r19
        or      r24, r0
        mov     r25, r1
6:      clr     r1
        brtc    7f
        com     r25             ; negative x
        com     r24
        com     r23
        neg     r22
        sbci    r23, 0xff
        sbci    r24, 0xff
        sbci    r25, 0xff
        clt
7:      ret
        .size   ctl_angle, .-ctl_angle

; uint8_t ctl_angles3(const float x[3] /* r25:r24 */, ctl_angle_t a[3] /* r23:r22 */):
; a[i] = ctl_angle(x[i]) for all three, and 1 when all three are finite (ctl_angle's T),
; 0 otherwise: the conversion and the finite check in one pass over the floats.
        .global ctl_angles3
        .type   ctl_angles3, @function
ctl_angles3:
        PUSH_REGS r14, r15, r16, r17, r28, r29
        movw    r28, r24        ; Y = x
        movw    r14, r22        ; the angles
        ldi     r16, 1          ; all finite so far
        ldi     r17, 3
1:      ld      r22, Y+
        ld      r23, Y+
        ld      r24, Y+
        ld      r25, Y+
        rcall   ctl_angle
        brtc    2f
        clr     r16
2:      movw    r30, r14
        st      Z+, r22
        st      Z+, r23
        st      Z+, r24
        st      Z+, r25
        movw    r14, r30
        dec     r17
        brne    1b
        mov     r24, r16
        POP_REGS r14, r15, r16, r17, r28, r29
        ret
        .size   ctl_angles3, .-ctl_angles3

; int32_t ctl_asr32(int32_t v /* r25..r22 */, uint8_t d /* r20 */): v >> d, arithmetic (toward
; -inf); uint32_t ctl_shr32(uint32_t v, uint8_t d): v >> d, logical; d >= 32 leaves the sign
; (or 0). Whole bytes first, then the last 3-7 bits as three MULs (and a MULSU for the signed
; top byte) by 2^(8 - d): bytes 1-4 of v 2^(8 - d), no bit loop (1 or 2 bits: a loop). T: arithmetic.
        .global ctl_asr32
        .type   ctl_asr32, @function
        .global ctl_shr32
        .type   ctl_shr32, @function
ctl_asr32:
        set
        rjmp    1f
ctl_shr32:
        clt
1:      clr     r21             ; the bytes shifted in: the sign's (asr) or 0
        brtc    2f
        sbrc    r25, 7
        com     r21
2:      cpi     r20, 32
        brlo    3f
        mov     r22, r21        ; d >= 32: all sign
        mov     r23, r21
        movw    r24, r22
        ret
3:      cpi     r20, 8
        brlo    4f
        mov     r22, r23
        mov     r23, r24
        mov     r24, r25
        mov     r25, r21
        subi    r20, 8
        rjmp    3b
4:      tst     r20
        breq    6f
        cpi     r20, 3          ; 1 or 2 bits: the loop is shorter
        brsh    8f
        brts    9f
10:     lsr     r25
        ror     r24
        ror     r23
        ror     r22
        dec     r20
        brne    10b
        ret
9:      asr     r25
        ror     r24
        ror     r23
        ror     r22
        dec     r20
        brne    9b
        ret
8:      ldi     r18, 8          ; t = 8 - d, f = 2^t
        sub     r18, r20
        POW2    r18, r19
        mul     r22, r19
        mov     r22, r1
        mul     r23, r19
        or      r22, r0
        mov     r23, r1
        mul     r24, r19
        or      r23, r0
        mov     r24, r1
        mov     r21, r25        ; (MULSU's range)
        brts    5f
        mul     r21, r19
        rjmp    7f
5:      mulsu   r21, r19        ; the top byte signed: its product's high byte sign-extended
7:      or      r24, r0
        mov     r25, r1
        clr     r1
6:      ret
        .size   ctl_asr32, .-ctl_asr32
        .size   ctl_shr32, .-ctl_shr32

; uint8_t ctl_shifts_below_2_15(uint32_t m /* r25..r22 */): the fewest right shifts n with
; m >> n < 2^15, i.e. max(0, bit length - 15): the top nonzero byte, then its bit length by
; three compares (no loop of 32-bit shifts).
        .global ctl_shifts_below_2_15
        .type   ctl_shifts_below_2_15, @function
ctl_shifts_below_2_15:
        ldi     r18, 10         ; top byte r25: n = 9 + bits(r25) (its top bit counted here)
        mov     r19, r25
        tst     r25
        brne    1f
        ldi     r18, 2          ; top byte r24: n = 1 + bits(r24) (the same)
        mov     r19, r24
        tst     r24
        brne    1f
        clr     r24             ; m < 2^16: 1 when bit 15 is set
        sbrc    r23, 7
        inc     r24
        ret
1:      cpi     r19, 0x10       ; n += bits(r19) - 1, r19 != 0
        brlo    2f
        subi    r18, lo8(-4)
        swap    r19
        andi    r19, 0x0f
2:      cpi     r19, 0x04
        brlo    3f
        subi    r18, lo8(-2)
        lsr     r19
        lsr     r19
3:      cpi     r19, 0x02
        brlo    4f
        inc     r18
4:      mov     r24, r18
        ret
        .size   ctl_shifts_below_2_15, .-ctl_shifts_below_2_15

; int32_t ctl_fixed(float x /* r25..r22 */, uint8_t frac_bits /* r20 */): x 2^frac_bits
; toward zero from the bits (as control/ctl_kernels.c): up = exponent - 150 + frac_bits,
; the 24-bit mantissa (implicit one set) shifted by up; up >= 8 (Inf too) saturates to
; +-(2^31 - 1), a shift of 24 or more down gives 0, NaN gives 0.
        .global ctl_fixed
        .type   ctl_fixed, @function
ctl_fixed:
        mov     r18, r25
        andi    r18, 0x7f
        cpi     r18, 0x7f       ; NaN: |bits| > 0x7f800000
        brne    1f
        cpi     r24, 0x80
        brlo    1f
        brne    fx_zero
        mov     r19, r23
        or      r19, r22
        brne    fx_zero
1:      bst     r25, 7          ; T = sign
        mov     r19, r24
        lsl     r19             ; C = the exponent's low bit
        mov     r19, r25
        rol     r19             ; biased exponent
        ori     r24, 0x80       ; m = r25:r24:r23:r22, the implicit one
        clr     r25
        clr     r21
        add     r19, r20        ; up = exponent + frac_bits - 150, 16 bits in r21:r19
        adc     r21, r21
        subi    r19, 150
        sbci    r21, 0
        tst     r21
        brmi    fx_down
        brne    fx_saturate     ; up >= 256
        cpi     r19, 8
        brsh    fx_saturate
        tst     r19
        breq    fx_sign
2:      lsl     r22             ; up in 1..7: left
        rol     r23
        rol     r24
        rol     r25
        dec     r19
        brne    2b
        rjmp    fx_sign
fx_saturate:
        ldi     r22, 0xff
        ldi     r23, 0xff
        ldi     r24, 0xff
        ldi     r25, 0x7f
        rjmp    fx_sign
fx_down:
        neg     r19             ; down = -up in 1..150 (r21 is 0xff)
        cpi     r19, 24
        brsh    fx_zero
3:      cpi     r19, 8          ; whole bytes first
        brlo    4f
        mov     r22, r23
        mov     r23, r24
        clr     r24
        subi    r19, 8
        rjmp    3b
4:      tst     r19
        breq    fx_sign
5:      lsr     r24
        ror     r23
        ror     r22
        dec     r19
        brne    5b
fx_sign:
        brtc    6f
        NEG32 r25, r24, r23, r22
6:      ret
fx_zero:
        clr     r22
        clr     r23
        movw    r24, r22
        ret
        .size   ctl_fixed, .-ctl_fixed

; bool ctl_all_finite(const float *v /* r25:r24 */, uint8_t n /* r22 */): false as soon as
; one float has an exponent of all ones (Inf, NaN): bit 7 of byte 2 and bits 0-6 of byte 3.
        .global ctl_all_finite
        .type   ctl_all_finite, @function
ctl_all_finite:
        movw    r30, r24
        ldi     r24, 1
        tst     r22
        breq    2f
1:      ldd     r18, Z+2
        ldd     r19, Z+3
        adiw    r30, 4
        sbrs    r18, 7
        rjmp    3f
        ori     r19, 0x80
        cpi     r19, 0xff
        breq    4f
3:      dec     r22
        brne    1b
2:      ret
4:      clr     r24
        ret
        .size   ctl_all_finite, .-ctl_all_finite

; bool ctl_torques_q30(const float tau[3] /* r25:r24 */, int32_t out[3] /* r23:r22 */)
; As the C twin (control/ctl_kernels.c): out = ctl_fixed(tau, 30) clamped to +-2^28
; (CTL_TAU_FF_MAX_Q30), 0 for Inf and NaN (then false). The clamp from the bits: below
; |tau| = 0.25 (|bits| 0x3e800000) ctl_fixed's result is below 2^28, from it on at least 2^28;
; the top two bytes decide both that and Inf / NaN (|bits| from 0x7f800000). Z = tau, X = out,
; r16 counts, r17 the result (ctl_fixed leaves X, Z, r16 and r17 alone).
        .global ctl_torques_q30
        .type   ctl_torques_q30, @function
ctl_torques_q30:
        push    r16
        push    r17
        movw    r30, r24
        movw    r26, r22
        ldi     r16, 3
        ldi     r17, 1
tq_next:
        ld      r22, Z+
        ld      r23, Z+
        ld      r24, Z+
        ld      r25, Z+
        mov     r18, r25        ; |bits|' top byte
        andi    r18, 0x7f
        cpi     r24, 0x80       ; from 0x7f80: Inf or NaN
        ldi     r19, 0x7f
        cpc     r18, r19
        brlo    1f
        clr     r17
        clr     r22
        clr     r23
        movw    r24, r22
        rjmp    tq_store
1:      cpi     r24, 0x80       ; from 0x3e80: the clamp
        ldi     r19, 0x3e
        cpc     r18, r19
        brsh    2f
        ldi     r20, 30
        rcall   ctl_fixed
        rjmp    tq_store
2:      ldi     r18, 0x10       ; 2^28 ...
        sbrc    r25, 7
        ldi     r18, 0xf0       ; ... or -2^28
        mov     r25, r18
        clr     r22
        clr     r23
        clr     r24
tq_store:
        st      X+, r22
        st      X+, r23
        st      X+, r24
        st      X+, r25
        dec     r16
        brne    tq_next
        mov     r24, r17
        pop     r17
        pop     r16
        ret
        .size   ctl_torques_q30, .-ctl_torques_q30

; acc (r25..r22) /= 4, rounding down
        .macro  ASR2_ACC
        .rept   2
        asr     r25
        ror     r24
        ror     r23
        ror     r22
        .endr
        .endm

; void ctl_jr_offdiag(const int16_t trig[6] /* r25:r24: s2 c2 s3 c3 s23 c23 */,
;                     const ctl_joint_fx_t j[3] /* r23:r22, 14 bytes each */,
;                     int16_t jr[6] /* r21:r20: writes e12, e13, e23 */)
; The off-diagonal entries of (J_R*)^T (control/model.c), sums modulo 2^32 rounded to Q18:
;   e12 = top16((c2 al1 + s2 be1) / 4 + c2 2d1 + ga2 2^14)
;   e13 = top16((c23 al1 + s23 be1) / 4 + c23 2d1 + c3 (ga2 / 2 + d2) + s3 nu2 / 2 + ga3 2^14)
;   e23 = top16((c3 al2 + s3 be2) / 4 + c3 2d2 + ga3 2^14)
; (divisions rounding down; the constants 2d1, 2d2, d2 from ctl_jr_const in flash).
; Accumulator r25..r22, product operands A = r21:r20 and B = r19:r18, r11 zero.
; the prologue of the kernels that end at restore_r11_r17_y (ctl_jr_offdiag's epilogue)
        .macro  SAVE_R11_R17_Y
        push    r11
        LINK_SAVE
        .endm

; The entries the image does not call (ctl_pressures_fx runs jr_body and the forces inside its
; own save) sit in sections of their own: --gc-sections leaves them to the tests and benches.
        .section .text.ctl_jr_offdiag, "ax", @progbits
        .global ctl_jr_offdiag
        .type   ctl_jr_offdiag, @function
ctl_jr_offdiag:
        SAVE_R11_R17_Y
        movw    r26, r20        ; X = jr[1]
        adiw    r26, 2
        call    jr_body
        jmp     restore_r11_r17_y
        .size   ctl_jr_offdiag, .-ctl_jr_offdiag
        .section .text.ctl_kernels, "ax", @progbits
restore_r11_r17_y:              ; (ctl_pressure_loop_q9 ends here too: the same registers saved)
        clr     r1
        LINK_RESTORE
        pop     r11
        ret

; The three entries into *X++ (jr[1], jr[2], then jr[4]) from trig (r25:r24, Y from here on)
; and j (r23:r22, Z from here on); r11-r17 and Y clobbered (ctl_jr_forces_pressures calls it
; too). Each sum starts with the product of the two whose A is not used again (jr_mul), then
; the other, so the one after the shift keeps its A.
jr_body:
        clr     r11
        movw    r28, r24        ; Y = trig
        ldi     r30, lo8(ctl_jr_const)
        ldi     r31, hi8(ctl_jr_const)
        lpm     r12, Z+         ; 2 d1
        lpm     r13, Z+
        lpm     r14, Z+         ; 2 d2
        lpm     r15, Z+
        lpm     r16, Z+         ; d2
        lpm     r17, Z
        movw    r30, r22        ; Z = j
        ldd     r18, Z+20       ; ga2d = ga2 / 2 + d2 (16 bits)
        ldd     r19, Z+21
        asr     r19
        ror     r18
        add     r16, r18
        adc     r17, r19
        ; e12
        ldd     r20, Y+0        ; s2 be1
        ldd     r21, Y+1
        ldd     r18, Z+4
        ldd     r19, Z+5
        rcall   jr_mul
        ldd     r20, Y+2        ; c2 al1
        ldd     r21, Y+3
        ldd     r18, Z+2
        ldd     r19, Z+3
        rcall   jr_smac
        ASR2_ACC
        movw    r18, r12        ; c2 2d1
        rcall   jr_smac
        ldd     r20, Z+20       ; ga2 2^14
        ldd     r21, Z+21
        rcall   jr_q14_round_store  ; jr[1]
        ; e13: the s3 nu2 / 2 part first, on the stack (byte 0 on top)
        ldd     r20, Y+4        ; s3 nu2
        ldd     r21, Y+5
        ldd     r18, Z+22
        ldd     r19, Z+23
        rcall   jr_mul
        asr     r25
        ror     r24
        ror     r23
        ror     r22
        push    r25
        push    r24
        push    r23
        push    r22
        ldd     r20, Y+8        ; s23 be1
        ldd     r21, Y+9
        ldd     r18, Z+4
        ldd     r19, Z+5
        rcall   jr_mul
        ldd     r20, Y+10       ; c23 al1
        ldd     r21, Y+11
        ldd     r18, Z+2
        ldd     r19, Z+3
        rcall   jr_smac
        ASR2_ACC
        pop     r18             ; + s3 nu2 / 2 (POP leaves the carry alone)
        pop     r19
        add     r22, r18
        adc     r23, r19
        pop     r18
        pop     r19
        adc     r24, r18
        adc     r25, r19
        movw    r18, r12        ; c23 2d1
        rcall   jr_smac
        ldd     r20, Y+6        ; c3 ga2d
        ldd     r21, Y+7
        movw    r18, r16
        rcall   jr_smac
        ldd     r20, Z+34       ; ga3 2^14
        ldd     r21, Z+35
        rcall   jr_q14_round_store  ; jr[2]
        ; e23
        adiw    r26, 2          ; jr[4]
        ldd     r20, Y+4        ; s3 be2
        ldd     r21, Y+5
        ldd     r18, Z+18
        ldd     r19, Z+19
        rcall   jr_mul
        ldd     r20, Y+6        ; c3 al2
        ldd     r21, Y+7
        ldd     r18, Z+16
        ldd     r19, Z+17
        rcall   jr_smac
        ASR2_ACC
        movw    r18, r14        ; c3 2d2
        rcall   jr_smac
        ldd     r20, Z+34       ; ga3 2^14
        ldd     r21, Z+35
        rjmp    jr_q14_round_store

; acc = A B: the top and bottom products moved in, then jr_smac's cross terms
jr_mul:
        S16_OUTER r20, r21, r18, r19, r22, r24
        rjmp    jr_cross
; acc += A B, signed (ctl_asm.h)
jr_smac:
        S16_OUTER_ADD r20, r21, r18, r19, r22, r23, r24, r25, r11
jr_cross:
        S16_CROSS r20, r21, r18, r19, r23, r24, r25, r11
        ret


; acc += A 2^14 (A 2^16 / 4 at bytes 1..3: r21 r20 r0, A shifted in place), then
; *X++ = (acc + 2^15) / 2^16 (the top half, rounded)
jr_q14_round_store:
        clr     r0
        asr     r21
        ror     r20
        ror     r0
        asr     r21
        ror     r20
        ror     r0
        add     r23, r0
        adc     r24, r20
        adc     r25, r21
        subi    r23, 0x80
        sbci    r24, 0xff
        sbci    r25, 0xff
        st      X+, r24
        st      X+, r25
        ret

; ctl_force_const entry i (control/ctl_model_kernels.h) into \lo, \hi (Z clobbered)
        .macro  LDK lo, hi, i
        ldi     r30, lo8(ctl_force_const + 2 * \i)
        ldi     r31, hi8(ctl_force_const + 2 * \i)
        lpm     \lo, Z+
        lpm     \hi, Z
        .endm

; r19:r18 = top16(2 v) for v = r19 r18 r27 r26 (the top half of v shifted left once, rounded)
        .macro  TOP16_X2
        lsl     r26
        rol     r27
        rol     r18
        rol     r19
        subi    r27, 0x80
        sbci    r18, 0xff
        sbci    r19, 0xff
        .endm

; P (r31 r30 r27 r26) = A (r21:r20) B (r19:r18), signed 16 x 16 bits, r11 zero: the cross
; terms' sign extension by SBC after MULSU (inline: a call and its return cost half as much)
        .macro  MUL16
        S16_MUL r20, r21, r18, r19, r26, r27, r30, r31, r11
        .endm

; P /= 2, rounding down
        .macro  ASR_P
        asr     r31
        ror     r30
        ror     r27
        ror     r26
        .endm

; ACC (r25..r22) += P, -= P
        .macro  ACC_ADD_P
        add     r22, r26
        adc     r23, r27
        adc     r24, r30
        adc     r25, r31
        .endm
        .macro  ACC_SUB_P
        sub     r22, r26
        sbc     r23, r27
        sbc     r24, r30
        sbc     r25, r31
        .endm

; A (r21:r20) = the trig value at \off of trig (r3:r2) / 2 + ctl_force_const entry \k: a (J_H*)^T
; row factor (modulo 2^16; Z clobbered, r19:r18 the constant)
        .macro  ROW off, k
        movw    r30, r2
        ldd     r20, Z+\off
        ldd     r21, Z+\off+1
        LDK     r18, r19, \k
        asr     r21
        ror     r20
        add     r20, r18
        adc     r21, r19
        .endm

; void ctl_forces_pressures(const int16_t trig[6] /* r25:r24: s2 c2 s3 c3 s23 c23 */,
;                           const ctl_model_fx_terms_t *m /* r23:r22 */, const ctl_angle_t x[3] /* r21:r20 */,
;                           const int32_t *tau_ff /* r19:r18, 0: none */, int32_t p[3] /* r17:r16 */)
; The contact forces, M x = (J_R*)^T f and p = B_R^-1 (M x - tau_s + tau_ff) as the C twin
; (control/ctl_kernels.c) writes them, sums modulo 2^32, chamber 3 first. m: three 14-byte joint
; terms (e at 0, tau at 10), then jr (e12 at 44, e13 at 46, e23 at 50).
; Accumulator ACC r25..r22, 16 x 16 products into P = r31 r30 r27 r26 (MUL16, inline), their
; operands A r21:r20 and B r19:r18; r11 zero; kept: trig r3:r2, Y = the chamber's joint terms
; (m + 28, + 14, + 0), x, tau_ff and p just past the chamber's element (r7:r6, r9:r8, r17:r16:
; read and written downwards; T set: no tau_ff), f3s r13:r12, f2s r15:r14, r10 the entry's frame flag.
;
; void ctl_jr_forces_pressures(const int16_t trig[6], ctl_model_fx_terms_t *m, const ctl_angle_t x[3],
;                              const int32_t *tau_ff, int32_t p[3])
; ctl_jr_offdiag(trig, m->j, m->jr) then ctl_forces_pressures(trig, m, x, tau_ff, p) under one
; register save: jr_body between the saves and the forces.
;
; void ctl_pressures_fx(const ctl_config_fx_t *k, const ctl_angle_t x[3], const int32_t tau_ff[3],
;                       int32_t p[3])   (control/model.h; the C twin is in ctl_kernels.c)
; ctl_all_joint_terms_fx(k->a, m.j) into a ctl_model_fx_terms_t m on the stack, then
; ctl_jr_forces_pressures(&k->s2, &m, x, tau_ff, p): the C function's frame and saves are the
; kernel's own (one save of 16 registers for the whole block).
        .section .text.ctl_jr_forces_pressures, "ax", @progbits
        .global ctl_jr_forces_pressures
        .type   ctl_jr_forces_pressures, @function
ctl_jr_forces_pressures:
        ldi     r30, 1
        jmp     fp_save
        .size   ctl_jr_forces_pressures, .-ctl_jr_forces_pressures
        .section .text.ctl_forces_pressures, "ax", @progbits
        .global ctl_forces_pressures
        .type   ctl_forces_pressures, @function
ctl_forces_pressures:
        clr     r30
        jmp     fp_save
        .size   ctl_forces_pressures, .-ctl_forces_pressures
        .section .text.ctl_kernels, "ax", @progbits
        .global ctl_pressures_fx
        .type   ctl_pressures_fx, @function
ctl_pressures_fx:
        ldi     r30, 2          ; the entry in r30: 2 ctl_pressures_fx, 1 ctl_jr_forces_pressures, 0 the forces
fp_save:
        PUSH_REGS r2, r3, r6, r7, r8, r9, r10, r11, r12, r13, r14, r15, r16, r17, r28, r29
        mov     r10, r30        ; r10: 1 when fp_done frees ctl_pressures_fx's frame
        lsr     r10
        cpi     r30, 1
        brlo    fp_main
        breq    fp_jr
        ; ctl_pressures_fx(k r25:r24, x r23:r22, tau_ff r21:r20, p r19:r18): the terms struct m
        ; in a frame at SP + 1 (Y), filled by ctl_all_joint_terms_fx(k->a, m.j) (C: r2-r17 and Y kept)
        in      r28, SP_L_IO
        in      r29, SP_H_IO
        sbiw    r28, FX_TERMS_SIZE
        in      r0, SREG_IO
        cli
        out     SP_H_IO, r29
        out     SREG_IO, r0     ; (the next instruction runs before any interrupt)
        out     SP_L_IO, r28
        adiw    r28, 1          ; Y = m
        movw    r2, r18         ; p, x, tau_ff, k
        movw    r6, r22
        movw    r8, r20
        movw    r12, r24
        movw    r22, r28        ; m.j, k->a = k
        call    ctl_all_joint_terms_fx
        movw    r24, r12        ; then ctl_jr_forces_pressures(&k->s2, &m, x, tau_ff, p), p, x and
        adiw    r24, CONFIG_TRIG_OFFSET ; tau_ff already where jr_body leaves them
        movw    r22, r28
        rjmp    fp_jr_body
fp_jr:
        movw    r2, r16         ; p, x, tau_ff where jr_body leaves them
        movw    r6, r20
        movw    r8, r18
fp_jr_body:
        movw    r26, r22        ; X = m->jr + 1
        adiw    r26, 44
        rcall   jr_body         ; Y = trig, Z = m after it
        movw    r24, r28
        movw    r22, r30
        movw    r20, r6
        movw    r18, r8
        movw    r16, r2
fp_main:
        clr     r11
        movw    r2, r24
        movw    r28, r22
        adiw    r28, 28         ; Y = &m->j[2]
        subi    r20, lo8(-12)   ; x + 3
        sbci    r21, hi8(-12)
        movw    r6, r20
        subi    r16, lo8(-12)   ; p + 3
        sbci    r17, hi8(-12)
        clt
        cp      r18, r11
        cpc     r19, r11
        brne    1f
        set                     ; no tau_ff
1:      subi    r18, lo8(-12)   ; tau_ff + 3
        sbci    r19, hi8(-12)
        movw    r8, r18
        ; f3 = m32(x16(x[2]), K3/l3), f3s = top16(4 f3)
        LDK     r20, r21, 0
        rcall   fp_x16_m32
        movw    r26, r22
        movw    r18, r24
        lsl     r26
        rol     r27
        rol     r18
        rol     r19
        TOP16_X2
        movw    r12, r18
        ; t3 = m32(f3, e33) / 4 -> p[2]
        ldd     r20, Y+0        ; e33
        ldd     r21, Y+1
        rcall   fp_m32
        ASR2_ACC
        LDK     r20, r21, 9
        rcall   fp_pressure
        ; f2 = m32(x16(x[1]), K2/l2) - m16(l3/l2 + c3 / 2, f3s), f2s = top16(2 f2)
        LDK     r20, r21, 1
        rcall   fp_x16_m32
        ROW     6, 3            ; c3
        movw    r18, r12
        MUL16
        ACC_SUB_P
        movw    r26, r22
        movw    r18, r24
        TOP16_X2
        movw    r14, r18
        ; t2 = m32(f2, e22) / 2 + m16(e23, f3s) / 4 -> p[1]
        ldd     r20, Y+0        ; e22
        ldd     r21, Y+1
        rcall   fp_m32
        asr     r25
        ror     r24
        ror     r23
        ror     r22
        ldd     r20, Y+36       ; e23
        ldd     r21, Y+37
        movw    r18, r12
        MUL16
        ASR_P
        ASR_P
        ACC_ADD_P
        LDK     r20, r21, 8
        rcall   fp_pressure
        ; f1 = m32(x16(x[0]), K1/l1) - 2 m16(l2/l1 + c2 / 2, f2s) - m16(row13, f3s) / 2
        LDK     r20, r21, 2
        rcall   fp_x16_m32
        ROW     2, 4            ; c2
        movw    r18, r14
        MUL16
        ACC_SUB_P
        ACC_SUB_P
        ; row13 = m16(c3, 2 l2/l1) / 2^16 + c23 / 2 + l3/l1 (modulo 2^16; c23 read through X:
        ; only the product's top half in r31:r30 is kept)
        movw    r30, r2
        ldd     r20, Z+6        ; c3
        ldd     r21, Z+7
        LDK     r18, r19, 6
        MUL16
        movw    r26, r2
        adiw    r26, 10
        ld      r20, X+         ; c23
        ld      r21, X
        asr     r21
        ror     r20
        add     r20, r30        ; the product's top half (rounding down)
        adc     r21, r31
        LDK     r18, r19, 5
        add     r20, r18
        adc     r21, r19
        movw    r18, r12
        MUL16
        ASR_P
        ACC_SUB_P
        ; t1 = m32(f1, e11) + m16(e12, f2s) + m16(e13, f3s) / 4 -> p[0]
        ldd     r20, Y+0        ; e11
        ldd     r21, Y+1
        rcall   fp_m32
        ldd     r20, Y+44       ; e12
        ldd     r21, Y+45
        movw    r18, r14
        MUL16
        ACC_ADD_P
        ldd     r20, Y+46       ; e13
        ldd     r21, Y+47
        movw    r18, r12
        MUL16
        ASR_P
        ASR_P
        ACC_ADD_P
        LDK     r20, r21, 7
        rcall   fp_pressure
        tst     r10             ; ctl_pressures_fx: its frame freed (SP is where it put it)
        breq    1f
        in      r28, SP_L_IO
        in      r29, SP_H_IO
        adiw    r28, FX_TERMS_SIZE
        in      r0, SREG_IO
        cli
        out     SP_H_IO, r29
        out     SREG_IO, r0
        out     SP_L_IO, r28
1:      clr     r1
        POP_REGS r2, r3, r6, r7, r8, r9, r10, r11, r12, r13, r14, r15, r16, r17, r28, r29
        ret

; ACC = m32(x16(x[c]), r21:r20): x[c] read downwards from r7:r6 (left pointing at it), clamped
; to +-2^25, times 16 (nibble swaps), then the product (falls into fp_m32)
fp_x16_m32:
        movw    r26, r6
        ld      r25, -X
        ld      r24, -X
        ld      r23, -X
        ld      r22, -X
        movw    r6, r26
        mov     r18, r25        ; the top byte 0xfe..0x01 (ACC in [-2^25, 2^25)): inside
        subi    r18, 0xfe
        cpi     r18, 4
        brlo    3f
        ldi     r18, 0x02       ; else ACC >= 2^25: 2^25 (2^25 itself too), ACC < -2^25: -2^25
        sbrc    r25, 7
        ldi     r18, 0xfe
        mov     r25, r18
        clr     r22
        clr     r23
        clr     r24
3:      swap    r25             ; ACC 16: each byte's low nibble up, the next one's high nibble in
        andi    r25, 0xf0
        swap    r24
        eor     r25, r24
        andi    r24, 0xf0
        eor     r25, r24
        swap    r23
        eor     r24, r23
        andi    r23, 0xf0
        eor     r24, r23
        swap    r22
        eor     r23, r22
        andi    r22, 0xf0
        eor     r23, r22
; ACC = m32(ACC, r21:r20) (ctl_mul_s32_u16's products; the top byte copied to r19, MULSU's
; range; r18, X, Z clobbered, r1 not cleared)
fp_m32:
        mov     r19, r25
        MUL_S32_U16 r22, r23, r24, r19, r20, r21, r18, r26, r27, r30, r31, r11
        movw    r22, r26
        movw    r24, r30
        ret

; p[c] = m32(ACC - tau_c + tau_ff[c], r21:r20): tau_c at Y+10, tau_ff[c] and p[c] just below
; r9:r8 and r17:r16 (both then pointing at them; T set: no tau_ff); Y moves to the next
; chamber's terms (14 bytes down)
fp_pressure:
        ldd     r18, Y+10
        sub     r22, r18
        ldd     r18, Y+11
        sbc     r23, r18
        ldd     r18, Y+12
        sbc     r24, r18
        ldd     r18, Y+13
        sbc     r25, r18
        sbiw    r28, 14
        brts    1f
        movw    r26, r8
        ld      r31, -X
        ld      r30, -X
        ld      r19, -X
        ld      r18, -X
        movw    r8, r26
        add     r22, r18
        adc     r23, r19
        adc     r24, r30
        adc     r25, r31
1:      mov     r19, r25        ; the product as fp_m32's, inline
        MUL_S32_U16 r22, r23, r24, r19, r20, r21, r18, r26, r27, r30, r31, r11
        movw    r22, r26        ; the product's low half out of X, then X = p[c]
        movw    r26, r16
        st      -X, r31
        st      -X, r30
        st      -X, r23
        st      -X, r22
        movw    r16, r26
        ret
        .size   ctl_pressures_fx, .-ctl_pressures_fx

; uint16_t ctl_div_q16(uint32_t n /* r25..r22 */, uint16_t d /* r21:r20 */): 16 steps of
; n <<= 1, q <<= 1, and when n's top half >= d: n -= d 2^16, q |= 1 (as the C twin).
        .global ctl_div_q16
        .type   ctl_div_q16, @function
ctl_div_q16:
        ldi     r18, 16
1:      lsl     r22             ; q's bits enter n's low half as n's own bits leave it: after
        rol     r23             ; 16 steps r23:r22 is q (no register of its own to shift)
        rol     r24
        rol     r25
        cp      r24, r20
        cpc     r25, r21
        brlo    2f
        sub     r24, r20
        sbc     r25, r21
        ori     r22, 1
2:      dec     r18
        brne    1b
        movw    r24, r22
        ret
        .size   ctl_div_q16, .-ctl_div_q16


; Z = \base + the joint's offset 4 i (r2); r1 zero
        .macro  AT base
        movw    r30, \base
        add     r30, r2
        adc     r31, r1
        .endm

; void ctl_integral_step(ctl_integral_t *it /* r25:r24 */, uint16_t gain_q16 /* r23:r22 */,
;                        const ctl_angle_t q[3] /* r21:r20 */, const ctl_angle_t q_d_now[3] /* r19:r18 */,
;                        const ctl_angle_t q_d_next[3] /* r17:r16 */, ctl_angle_t q_next[3] /* r15:r14 */)
; As the C twin (control/ctl_kernels.c), per joint i: e = (q_d_now - q + 128) / 2^8 clamped
; to +-32767, step = (e gain) / 2^8 (floor); unless step is 0 or its sign is sat[i], shift[i]
; += step clamped to +-CTL_INTEGRAL_LIMIT_ANGLE; q_next = q_d_next + shift[i] (modulo 2^32).
; it: shift[3] (int32) then sat[3] (int8). Y = it, r2 = 4 i, e in r26:r25 (24 bits with r27),
; step r5:r4:r3 (the product's bytes 1..3), the shift in r27..r24. Gain 0 (the integral action
; off) makes every step 0: the T flag set, each joint goes straight to q_next = q_d_next + shift.
#define LIM CTL_INTEGRAL_LIMIT_ANGLE
#if LIM >= (1L << 24) || ((-(LIM) >> 16) & 0xff) == 0xff
#error "ctl_integral_step's fast range checks take the clamp below 2^24 with -LIM's byte 2 below 0xff"
#endif
        .global ctl_integral_step
        .type   ctl_integral_step, @function
ctl_integral_step:
        PUSH_REGS r2, r3, r4, r5, r28, r29
        movw    r28, r24
        clr     r2
        clt
        cp      r22, r1
        cpc     r23, r1
        brne    ig_joint
        set
        rjmp    ig_keep
ig_joint:
        AT      r18             ; e = q_d_now - q + 128
        ld      r24, Z
        ldd     r25, Z+1
        ldd     r26, Z+2
        ldd     r27, Z+3
        AT      r20
        ld      r0, Z
        sub     r24, r0
        ldd     r0, Z+1
        sbc     r25, r0
        ldd     r0, Z+2
        sbc     r26, r0
        ldd     r0, Z+3
        sbc     r27, r0
        subi    r24, 0x80
        sbci    r25, 0xff
        sbci    r26, 0xff
        sbci    r27, 0xff
        mov     r30, r26        ; fast: e's top byte the sign of r26 and e not -2^15: inside
        lsl     r30
        sbc     r30, r30
        cp      r30, r27
        brne    9f
        cpi     r25, 0x00
        ldi     r30, 0x80
        cpc     r26, r30
        brne    2f
9:      cpi     r25, 0x00       ; e / 2^8 >= 2^15: 32767
        ldi     r30, 0x80
        cpc     r26, r30
        cpc     r27, r1
        brlt    1f
        ldi     r25, 0xff
        ldi     r26, 0x7f
        rjmp    2f
1:      cpi     r25, 0x01       ; below -32767: -32767
        ldi     r30, 0x80
        cpc     r26, r30
        ldi     r30, 0xff
        cpc     r27, r30
        brge    2f
        ldi     r25, 0x01
        ldi     r26, 0x80
2:      clr     r24             ; step: e (r26:r25, signed) times the gain, unsigned MULs
        mul     r25, r22        ; eL gL: its high byte
        mov     r3, r1
        mul     r26, r23        ; eH gH at 2
        movw    r4, r0
        mul     r25, r23        ; eL gH at 1
        add     r3, r0
        adc     r4, r1
        adc     r5, r24
        mul     r26, r22        ; eH gL at 1
        add     r3, r0
        adc     r4, r1
        adc     r5, r24
        clr     r1
        sbrs    r26, 7          ; e < 0: e = eU - 2^16, the gain off byte 2
        rjmp    3f
        sub     r4, r22
        sbc     r5, r23
3:      mov     r25, r3         ; step 0: the shift stays
        or      r25, r4
        or      r25, r5
        brne    0f
        rjmp    ig_keep
0:
        mov     r26, r2         ; sat[i] = it + 12 + i
        lsr     r26
        lsr     r26
        movw    r30, r28
        add     r30, r26
        adc     r31, r1
        ldd     r25, Z+12
        ldi     r26, 1          ; the step's sign
        sbrc    r5, 7
        ldi     r26, 0xff
        cp      r26, r25        ; towards a saturated chamber: the shift stays
        brne    0f
        rjmp    ig_keep
0:
        AT      r28             ; shift + step (sign-extended)
        ld      r24, Z
        ldd     r25, Z+1
        ldd     r26, Z+2
        ldd     r27, Z+3
        add     r24, r3
        adc     r25, r4
        adc     r26, r5
        adc     r27, r1
        sbrc    r5, 7
        dec     r27
        tst     r27             ; fast: 0 <= s < (LIM's top two bytes) 2^16, inside
        brne    7f
        cpi     r26, hlo8(LIM)
        brlo    5f
        rjmp    8f
7:      cpi     r27, 0xff       ; fast: s >= 0xff 2^24 + (-LIM's byte 2 + 1) 2^16 > -LIM, inside
        brne    8f
        cpi     r26, ((-(LIM) >> 16) & 0xff) + 1
        brsh    5f
8:      cpi     r24, lo8(LIM + 1)       ; above LIM: LIM
        ldi     r30, hi8(LIM + 1)
        cpc     r25, r30
        ldi     r30, hlo8(LIM + 1)
        cpc     r26, r30
        ldi     r30, hhi8(LIM + 1)
        cpc     r27, r30
        brlt    4f
        ldi     r24, lo8(LIM)
        ldi     r25, hi8(LIM)
        ldi     r26, hlo8(LIM)
        ldi     r27, hhi8(LIM)
        rjmp    5f
4:      cpi     r24, lo8(-(LIM))        ; below -LIM: -LIM
        ldi     r30, hi8(-(LIM))
        cpc     r25, r30
        ldi     r30, hlo8(-(LIM))
        cpc     r26, r30
        ldi     r30, hhi8(-(LIM))
        cpc     r27, r30
        brge    5f
        ldi     r24, lo8(-(LIM))
        ldi     r25, hi8(-(LIM))
        ldi     r26, hlo8(-(LIM))
        ldi     r27, hhi8(-(LIM))
5:      AT      r28
        st      Z, r24
        std     Z+1, r25
        std     Z+2, r26
        std     Z+3, r27
        rjmp    ig_next
ig_keep:
        AT      r28
        ld      r24, Z
        ldd     r25, Z+1
        ldd     r26, Z+2
        ldd     r27, Z+3
ig_next:
        AT      r16             ; q_next = q_d_next + shift
        ld      r0, Z
        add     r24, r0
        ldd     r0, Z+1
        adc     r25, r0
        ldd     r0, Z+2
        adc     r26, r0
        ldd     r0, Z+3
        adc     r27, r0
        AT      r14
        st      Z, r24
        std     Z+1, r25
        std     Z+2, r26
        std     Z+3, r27
        ldi     r24, 4
        add     r2, r24
        mov     r24, r2
        cpi     r24, 12
        brsh    6f
        brts    ig_keep
        rjmp    ig_joint
6:      pop     r29
        pop     r28
        pop     r5
        pop     r4
        pop     r3
        pop     r2
        ret
        .size   ctl_integral_step, .-ctl_integral_step
#undef LIM

; void ctl_pressure_loop_q9(const ctl_loop_gains_t *g /* r25:r24 */, const int32_t p_law_q9[3] /* r23:r22 */,
;                           const int32_t p_meas_q9[3] /* r21:r20 */, ctrl_output_t *out /* r19:r18 */)
; As the C twin (control/ctl_kernels.c), in two passes over the chambers. First the commands:
; q = p_law clamped to p_max (the larger first, then below 0: CTRL_FLAG_CLAMPED in the T flag,
; OR-ed into out->flags once), stored to out->p_cmd_q9. Then the demands, reading the commands
; back: dp = q - p_meas (INT32_MAX when both p_meas and the difference are negative),
; d = (dp gain_m) / 2^16 floor (ctl_mul_s32_u16's products inline), |d| shifted by
; demand_frac - 15, at most 32767, d's sign restored. Down: a byte, then the bits below a byte
; as a product by 2^(8 - bits) (r11, from the prologue) and a byte down; up (gains above
; 2^-7 /Pa): bit by bit, saturated once a bit passes 2^15. demand_frac <= CTL_DEMAND_FRAC_MAX.
; Pass 1: X = p_law, Y = out, r19:r18:r13:r12 = p_max, r25..r22 = q, r16 counts.
; Pass 2: X = out->p_cmd_q9, Y = out->valve_demand_q15, Z = p_meas; dp bytes 0..3 in r24, r25,
; r23, r22 (byte 3 in MULSU's range), product byte 1 r12, bytes 2..5 r18..r21 (then |d|, then
; the demand), r13 zero, r15 demand_frac - 15, r14 X's end, r17:r16 gain_m.
#if CTL_OUT_P_CMD_OFFSET != 0 || CTL_OUT_DEMAND_OFFSET != 12 || CTL_GAINS_P_MAX_OFFSET != 0
#error "ctl_pressure_loop_q9 takes the demands right after the commands, p_max at the gains' start"
#endif
        .global ctl_pressure_loop_q9
        .type   ctl_pressure_loop_q9, @function
ctl_pressure_loop_q9:
        SAVE_R11_R17_Y
        movw    r28, r18        ; Y = out
        movw    r26, r22        ; X = p_law
        movw    r30, r24        ; Z = g
        ldd     r12, Z+0        ; p_max
        ldd     r13, Z+1
        ldd     r18, Z+2
        ldd     r19, Z+3
        ldi     r16, 3
        clt                     ; T: a command clamped
1:      ld      r22, X+         ; q = p_law[i]
        ld      r23, X+
        ld      r24, X+
        ld      r25, X+
        cp      r12, r22        ; p_max - q (signed)
        cpc     r13, r23
        cpc     r18, r24
        cpc     r19, r25
        brge    2f
        movw    r22, r12        ; above p_max: exactly p_max
        movw    r24, r18
        set
        rjmp    3f
2:      sbrs    r25, 7
        rjmp    3f
        clr     r22             ; below 0: 0
        clr     r23
        movw    r24, r22
        set
3:      st      Y+, r22
        st      Y+, r23
        st      Y+, r24
        st      Y+, r25
        dec     r16
        brne    1b
        brtc    4f
        ldd     r19, Y+CTL_OUT_FLAGS_OFFSET-CTL_OUT_DEMAND_OFFSET
        ori     r19, CTL_OUT_FLAG_CLAMPED
        std     Y+CTL_OUT_FLAGS_OFFSET-CTL_OUT_DEMAND_OFFSET, r19
4:      ldd     r16, Z+CTL_GAINS_GAIN_M_OFFSET
        ldd     r17, Z+CTL_GAINS_GAIN_M_OFFSET+1
        ldd     r19, Z+CTL_GAINS_FRAC_OFFSET
        subi    r19, 15
        mov     r15, r19        ; demand_frac - 15: < 0 shifts up
        clr     r11             ; a shift down's bits below a byte as a factor 2^(8 - bits)
        andi    r19, 7          ; (0: none; unused when shifting up)
        breq    22f
        ldi     r18, 0x80
20:     dec     r19
        breq    21f
        lsr     r18
        rjmp    20b
21:     mov     r11, r18
22:     movw    r26, r28        ; X = out->p_cmd_q9
        sbiw    r26, 12
        mov     r14, r28        ; X's end: the demands
        movw    r30, r20        ; Z = p_meas
        clr     r13
5:      ld      r24, X+         ; q
        ld      r25, X+
        ld      r23, X+
        ld      r22, X+
        ld      r18, Z+         ; p_meas
        ld      r19, Z+
        ld      r20, Z+
        ld      r21, Z+
        sub     r24, r18        ; dp = q - p_meas (modulo 2^32)
        sbc     r25, r19
        sbc     r23, r20
        sbc     r22, r21
        and     r21, r22        ; both negative: a positive difference wrapped
        brpl    6f
        ldi     r24, 0xff
        ldi     r25, 0xff
        ldi     r23, 0xff
        ldi     r22, 0x7f
6:      MUL_S32_U16 r24, r25, r23, r22, r16, r17, r12, r18, r19, r20, r21, r13 ; d = (dp gain_m) / 2^16
        bst     r21, 7          ; T: d < 0; r21..r18 = |d|
        brtc    7f
        NEG32 r21, r20, r19, r18
7:      sbrc    r15, 7
        rjmp    12f
        sbrs    r15, 3          ; shift down by demand_frac - 15 (0..15): a byte,
        rjmp    9f
        mov     r18, r19
        mov     r19, r20
        mov     r20, r21
        clr     r21
9:      tst     r11             ; then the bits: the product by 2^(8 - bits), a byte down
        breq    10f             ; (each byte's high part ORs into the next one's low bits;
        mul     r18, r11        ; byte 3 is left as it is: nonzero exactly when its bits land
        mov     r18, r1         ; in bytes 3 or 2 of the result, which then saturates: all
        mul     r19, r11        ; the check at 10 asks)
        or      r18, r0
        mov     r19, r1
        mul     r20, r11
        or      r19, r0
        mov     r20, r1
10:     or      r21, r20        ; at most 32767
        brne    11f
        sbrs    r19, 7
        rjmp    14f
11:     ldi     r18, 0xff
        ldi     r19, 0x7f
14:     brtc    15f             ; d's sign
        neg     r19
        neg     r18
        sbc     r19, r13
15:     st      Y+, r18
        st      Y+, r19
        cpse    r26, r14        ; (beyond a branch's reach)
        rjmp    5b
        rjmp    restore_r11_r17_y ; ctl_jr_offdiag's epilogue: r1 cleared, r11-r17 and Y restored
12:     mov     r24, r15        ; shift up by 15 - demand_frac (1..15), saturated once a bit
16:     lsl     r18             ; passes 2^16 (the top bytes and 2^15 are checked at 10)
        rol     r19
        brcs    11b
        inc     r24
        brne    16b
        rjmp    10b
        .size   ctl_pressure_loop_q9, .-ctl_pressure_loop_q9
