; The control step's arithmetic kernels in AVR assembly (declared in control/ctl_kernels.h,
; portable C twins in control/ctl_kernels.c: the same bits for every input).
; avr-gcc ABI: arguments from r25:r24 down, results in r25..r22; r18-r27, r30-r31 free to
; use, r1 zero on return, r2-r17 and r28-r29 saved (none of them used here).
; MULS takes r16-r31, MULSU and FMUL r16-r23: the operands are moved there first.

        .section .text.ctl_kernels, "ax", @progbits

; int32_t ctl_mul_s16_s16(int16_t a /* r25:r24 */, int16_t b /* r23:r22 */)
; a b = aH bH 2^16 + (aH bL + bH aL) 2^8 + aL bL, the cross terms signed x unsigned:
; MULSU's carry is the sign of its product, SBC folds the sign extension into the top byte.
        .global ctl_mul_s16_s16
        .type   ctl_mul_s16_s16, @function
ctl_mul_s16_s16:
        movw    r20, r24        ; a -> r21:r20 (MULSU's range)
        clr     r19             ; zero
        muls    r21, r23        ; aH bH -> bytes 2, 3
        movw    r26, r0
        mul     r20, r22        ; aL bL -> bytes 0, 1
        movw    r30, r0
        mulsu   r21, r22        ; aH bL (signed x unsigned) at byte 1
        sbc     r27, r19
        add     r31, r0
        adc     r26, r1
        adc     r27, r19
        mulsu   r23, r20        ; bH aL at byte 1
        sbc     r27, r19
        add     r31, r0
        adc     r26, r1
        adc     r27, r19
        clr     r1
        movw    r22, r30
        movw    r24, r26
        ret
        .size   ctl_mul_s16_s16, .-ctl_mul_s16_s16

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

; int32_t ctl_mul_s32_u16(int32_t a /* r25..r22 */, uint16_t b /* r21:r20 */)
; Bytes 2..5 of the 48-bit product. Accumulator: byte 1 r18, 2 r26, 3 r27, 4 r30, 5 r31;
; r19 zero; a3 goes to r22 (MULSU's range) once a0 has been used.
        .global ctl_mul_s32_u16
        .type   ctl_mul_s32_u16, @function
ctl_mul_s32_u16:
        clr     r19
        mul     r22, r20        ; a0 b0 at 0: only its high byte matters
        mov     r18, r1
        mul     r23, r21        ; a1 b1 at 2
        movw    r26, r0
        mul     r22, r21        ; a0 b1 at 1
        mov     r22, r25        ; a3
        add     r18, r0
        adc     r26, r1
        adc     r27, r19        ; no carry out: hi(a1 b1) <= 0xfe
        mulsu   r22, r21        ; a3 (signed) b1 at 4: bytes 4, 5
        movw    r30, r0
        mul     r23, r20        ; a1 b0 at 1
        add     r18, r0
        adc     r26, r1
        adc     r27, r19
        adc     r30, r19
        adc     r31, r19
        mul     r24, r20        ; a2 b0 at 2
        add     r26, r0
        adc     r27, r1
        adc     r30, r19
        adc     r31, r19
        mul     r24, r21        ; a2 b1 at 3
        add     r27, r0
        adc     r30, r1
        adc     r31, r19
        mulsu   r22, r20        ; a3 (signed) b0 at 3
        sbc     r31, r19        ; its sign extension into byte 5
        add     r27, r0
        adc     r30, r1
        adc     r31, r19
        clr     r1
        movw    r22, r26
        movw    r24, r30
        ret
        .size   ctl_mul_s32_u16, .-ctl_mul_s32_u16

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
        rcall   sin_add_step
        rcall   sin_to_q15
        mov     r16, r25        ; negate in quadrants 1, 2: bit 0 xor bit 1
        lsr     r16
        eor     r16, r25
        sbrc    r16, 0
        rcall   neg_store_x
        sbrs    r16, 0
        rcall   store_x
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
        rcall   sin_sub_step
        rcall   sin_to_q15
        movw    r26, r28
        sbrc    r25, 1          ; negate in quadrants 2, 3
        rcall   neg_store_x
        sbrs    r25, 1
        rcall   store_x
        clr     r1
        pop     r29
        pop     r28
        pop     r17
        pop     r16
        ret

; v (r21..r18) += d (r17:r16) f (r23:r22) / 2^8, floor (clr keeps the carry)
sin_add_step:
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
        ret

; v -= d f / 2^8
sin_sub_step:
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
        ret

; Q31 v (r21..r18) to Q15 in r21:r20: (v + 2^15) / 2^16, 32767 when v >= 0x7fff8000
sin_to_q15:
        subi    r19, 0x80       ; + 0x8000
        sbci    r20, 0xff
        sbci    r21, 0xff
        sbrs    r21, 7
        ret
        ldi     r20, 0xff
        ldi     r21, 0x7f
        ret

; *X = -(r21:r20) / *X = r21:r20
neg_store_x:
        neg     r21
        neg     r20
        sbc     r21, r1         ; r1 = 0
store_x:
        st      X+, r20
        st      X, r21
        ret
        .size   ctl_sincos_q15, .-ctl_sincos_q15

; int32_t ctl_lerp_row(const __flash int16_t *row /* r25:r24 */, uint16_t f /* r23:r22 */,
;                      int16_t *out /* r21:r20 */, uint8_t pairs /* r18 */)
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

; void ctl_link_sincos(uint8_t link /* r24 */, ctl_angle_t a /* r23..r20 */,
;                      int32_t *s /* r19:r18 */, int32_t *c /* r17:r16 */)
; Table link of ctl_link_tab (257 int32 samples each); first quadrant sb = lerp of samples
; k, k + 1; cb = v[256 - k] - the step from v[255 - k]; placed by the quadrant as in
; ctl_sincos_q15 (32-bit negations).
        .global ctl_link_sincos
        .type   ctl_link_sincos, @function
ctl_link_sincos:
        push    r12
        push    r13
        push    r14
        push    r15
        push    r16
        push    r17
        push    r28
        push    r29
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
        sbrc    r24, 0
        rcall   neg32
        rcall   store32_x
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
        sbrc    r15, 1          ; negate in quadrants 2, 3
        rcall   neg32
        rcall   store32_x
        clr     r1
        pop     r29
        pop     r28
        pop     r17
        pop     r16
        pop     r15
        pop     r14
        pop     r13
        pop     r12
        ret

; r19..r16 = -(r19..r16)
neg32:
        com     r19
        com     r18
        com     r17
        neg     r16
        sbci    r17, 0xff
        sbci    r18, 0xff
        sbci    r19, 0xff
        ret

; *X = r19..r16
store32_x:
        st      X+, r16
        st      X+, r17
        st      X+, r18
        st      X, r19
        ret
        .size   ctl_link_sincos, .-ctl_link_sincos
