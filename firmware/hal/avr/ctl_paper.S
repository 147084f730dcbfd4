; The paper law's wrist solve in AVR assembly: ctl_paper_target (declared in control/kinematics.h,
; its portable C twin at the end of control/ctl_kernels.c: the same bits for every input).
; The glue around the kernels it calls (ctl_mul_s32_u16, ctl_shr32, ctl_shifts_below_2_15,
; ctl_div_q16, ctl_sincos_q15 of ctl_kernels.S) in registers: C paid a -mcall-prologues
; save and restore and a frame for each of its helpers.
; avr-gcc ABI: arguments from r25:r24 down, results in r25..r22; r18-r27, r30, r31 free to use,
; r1 zero on return, r2-r17 and r28-r29 saved. MULS takes r16-r31, MULSU r16-r23.

#include "control/kinematics.h" /* CTL_PAPER_REC_NUM, CTL_PAPER_QUARTER_PI_Q16 (numbers only) */
#include "hal/avr/ctl_asm.h"     /* S16_MAC, NEG32, PUSH_REGS, POP_REGS */

; the top halves (Q16 m) of the FK terms in ctl_fk_terms_t (c1, s1, c12, s12, c123, s123 int32)
#define T_C1    2
#define T_S1    6
#define T_C12   10
#define T_S12   14
#define T_C123  18
#define T_S123  22

        .section .text.ctl_paper, "ax", @progbits

; acc r25..r22 += r17:r16 x r19:r18 (signed 16 x 16, modulo 2^32; r2 zero), as ctl_dot_s16's
; terms; pp_smac0 clears acc first. r1:r0 clobbered.
pp_smac0:
        clr     r22
        clr     r23
        movw    r24, r22
pp_smac:
        S16_MAC r16, r17, r18, r19, r22, r23, r24, r25, r2
        ret

; acc = |acc| (pp_abs), acc = -acc (pp_neg), modulo 2^32
pp_abs:
        sbrs    r25, 7
        ret
pp_neg:
        NEG32 r25, r24, r23, r22
        ret

; acc = 2 ctl_mul_s32_u16(A rs, K): the linearised last link, A r17:r16, rs r5:r4,
; K r21:r20 (kept); r18, r19, r26, r27, r30, r31 clobbered
pp_link3:
        movw    r18, r4
        rcall   pp_smac0
        call    ctl_mul_s32_u16
        lsl     r22
        rol     r23
        rol     r24
        rol     r25
        ret

; acc = ctl_mul_s32_u16(acc, rec r15:r14) 2^n (n r12 signed): right shifts as ctl_asr32
; (toward -inf), left shifts saturated to +-INT32_MAX (INT32_MIN too), as the twin's
; paper_shift; r18-r21, r26, r27, r30, r31 clobbered
pp_scale:
        movw    r20, r14
        call    ctl_mul_s32_u16
        mov     r20, r12
        tst     r20
        brpl    1f
        neg     r20             ; -n in 1..128
        rjmp    pp_asr          ; (its ret is ours)
1:      breq    3f
2:      lsl     r22
        rol     r23
        rol     r24
        rol     r25
        brvs    5f              ; the sign changed: saturate by the sign it had (C)
        dec     r20
        brne    2b
3:      cpi     r25, 0x80       ; INT32_MIN: -INT32_MAX
        cpc     r24, r2
        cpc     r23, r2
        cpc     r22, r2
        brne    4f
        inc     r22
4:      ret
5:      sbc     r23, r23        ; C set: -INT32_MAX 0x80000001, else INT32_MAX 0x7fffffff
        com     r23
        mov     r24, r23
        mov     r22, r23
        ori     r22, 1
        mov     r25, r23
        subi    r25, 0x80
        ret

; acc = acc >> d (arithmetic, toward -inf) for d r20 in 0..255, as ctl_asr32: whole bytes
; first (the sign byte shifted in), then the last 1-7 bits by three MULs and a MULSU with
; 2^(8 - d), OR'ed (no bit loop). r0, r1, r18-r21 clobbered.
pp_asr:
        mov     r21, r25        ; the sign byte
        lsl     r21
        sbc     r21, r21
1:      cpi     r20, 8
        brlo    2f
        mov     r22, r23
        mov     r23, r24
        mov     r24, r25
        mov     r25, r21
        subi    r20, 8
        rjmp    1b
2:      tst     r20
        breq    3f
        ldi     r19, 8          ; t = 8 - d, 2^t from its three bits (bit 2 as a nibble swap)
        sub     r19, r20
        ldi     r18, 1
        sbrc    r19, 1
        ldi     r18, 4
        sbrc    r19, 0
        lsl     r18
        sbrc    r19, 2
        swap    r18
        mul     r22, r18
        mov     r22, r1
        mul     r23, r18
        or      r22, r0
        mov     r23, r1
        mul     r24, r18
        or      r23, r0
        mov     r24, r1
        mov     r19, r25        ; (MULSU's range)
        mulsu   r19, r18        ; the top byte signed
        or      r24, r0
        mov     r25, r1
3:      ret

; x[i] += acc, x[i + 1] -= acc (modulo 2^32) for Y = &x[i]; Y = &x[i + 1] on return
pp_apply:
        ld      r0, Y
        add     r0, r22
        st      Y+, r0
        ld      r0, Y
        adc     r0, r23
        st      Y+, r0
        ld      r0, Y
        adc     r0, r24
        st      Y+, r0
        ld      r0, Y
        adc     r0, r25
        st      Y+, r0
        ldd     r0, Y+0
        sub     r0, r22
        std     Y+0, r0
        ldd     r0, Y+1
        sbc     r0, r23
        std     Y+1, r0
        ldd     r0, Y+2
        sbc     r0, r24
        std     Y+2, r0
        ldd     r0, Y+3
        sbc     r0, r25
        std     Y+3, r0
        ret

; uint8_t ctl_paper_target(const ctl_angle_t q[3] /* r25:r24 */, const ctl_fk_terms_t *t /* r23:r22 */,
;                          const ctl_pose_fx_t *y /* r21:r20 */, const ctl_pose_fx_t *w /* r19:r18 */,
;                          ctl_angle_t x[3] /* r17:r16 */)
; As the C twin: det = c1 s12 - s1 c12; ctl_paper_band(|det|) (C: in the singular band the damped
; reciprocal, flagged), else 1/det as rec 2^-e (rec = CTL_PAPER_REC_NUM / dn, |det| = dn 2^e);
; x = q + (0, 0, r3) with r3 = w.th - y.th; the residual (R1, R2) = (w - y) + 2 m32(l3 (s, -c) rs,
; pi/4) with rs = r3 / 2^8 clamped; sh normalises it to (x16, y16); a = dq1 = shift(m32(c12 x16
; + s12 y16, rec), sh - 6 - e), b = dq1 + dq2 = -shift(m32(c1 x16 + s1 y16, rec), ...), both
; negated for det < 0; x[0] += a, x[1] += b - a, x[2] -= b; returns 1 when damped.
; Kept: q r5:r4 (then rs), y r7:r6 and w r9:r8 (then R1, then x16 and y16), t r11:r10, e / n r12,
; neg r13, rec r15:r14 (pushed with the damped flag while R2 holds r15..r12), sh r3 (neg until
; the reciprocal is known), r2 zero, Y = x.
        .global ctl_paper_target
        .type   ctl_paper_target, @function
ctl_paper_target:
        PUSH_REGS r2, r3, r4, r5, r6, r7, r8, r9, r10, r11, r12, r13, r14, r15, r16, r17, r28, r29
        clr     r2
        movw    r28, r16        ; Y = x
        movw    r4, r24         ; q
        movw    r6, r20         ; y
        movw    r8, r18         ; w
        movw    r10, r22        ; t
        movw    r30, r22        ; Z = t
        ldd     r16, Z+T_C1     ; det = c1 s12 + s1 (-c12)
        ldd     r17, Z+T_C1+1
        ldd     r18, Z+T_S12
        ldd     r19, Z+T_S12+1
        rcall   pp_smac0
        ldd     r16, Z+T_S1
        ldd     r17, Z+T_S1+1
        ldd     r18, Z+T_C12
        ldd     r19, Z+T_C12+1
        com     r19             ; -c12 in 16 bits (as the twin's (int16_t)-c12)
        neg     r18
        sbci    r19, 0xff
        rcall   pp_smac
        clr     r3              ; neg
        sbrc    r25, 7
        inc     r3
        rcall   pp_abs
        movw    r12, r22        ; |det|
        movw    r14, r24
        clr     r1
        call    ctl_paper_band  ; r25: damped, then e r24, rec r23:r22
        mov     r16, r25
        tst     r25
        breq    1f
        mov     r12, r24
        movw    r14, r22
        rjmp    2f
1:      movw    r22, r12        ; e = the shifts below 2^15, dn = |det| >> e
        movw    r24, r14
        call    ctl_shifts_below_2_15
        mov     r20, r24
        movw    r22, r12
        movw    r24, r14
        mov     r12, r20
        call    ctl_shr32
        movw    r20, r22
        ldi     r22, lo8(CTL_PAPER_REC_NUM)
        ldi     r23, hi8(CTL_PAPER_REC_NUM)
        ldi     r24, hlo8(CTL_PAPER_REC_NUM)
        ldi     r25, hhi8(CTL_PAPER_REC_NUM)
        call    ctl_div_q16     ; rec = CTL_PAPER_REC_NUM / dn
        movw    r14, r24
2:      mov     r13, r3         ; neg
        push    r16             ; damped
        push    r12
        push    r13
        push    r14
        push    r15
        ; the residual w - y: D1 (x) -> r9..r6, D2 (y) -> r15..r12, r3 (theta) -> acc
        movw    r26, r6         ; X = y
        movw    r30, r8         ; Z = w
        ldd     r6, Z+0
        ldd     r7, Z+1
        ldd     r8, Z+2
        ldd     r9, Z+3
        ld      r0, X+
        sub     r6, r0
        ld      r0, X+
        sbc     r7, r0
        ld      r0, X+
        sbc     r8, r0
        ld      r0, X+
        sbc     r9, r0
        ldd     r12, Z+4
        ldd     r13, Z+5
        ldd     r14, Z+6
        ldd     r15, Z+7
        ld      r0, X+
        sub     r12, r0
        ld      r0, X+
        sbc     r13, r0
        ld      r0, X+
        sbc     r14, r0
        ld      r0, X+
        sbc     r15, r0
        ldd     r22, Z+8
        ldd     r23, Z+9
        ldd     r24, Z+10
        ldd     r25, Z+11
        ld      r0, X+
        sub     r22, r0
        ld      r0, X+
        sbc     r23, r0
        ld      r0, X+
        sbc     r24, r0
        ld      r0, X+
        sbc     r25, r0
        ; x = q + (0, 0, r3)
        movw    r26, r4         ; X = q
        ldi     r16, 8
3:      ld      r0, X+
        st      Y+, r0
        dec     r16
        brne    3b
        ld      r0, X+
        add     r0, r22
        st      Y+, r0
        ld      r0, X+
        adc     r0, r23
        st      Y+, r0
        ld      r0, X+
        adc     r0, r24
        st      Y+, r0
        ld      r0, X+
        adc     r0, r25
        st      Y+, r0
        sbiw    r28, 12
        ; rs = r3 / 2^8 (bytes 3..1) clamped to +-32767 -> r5:r4
        mov     r18, r23
        mov     r19, r24
        mov     r0, r24         ; byte 3 as byte 2's sign: the value fits 16 bits
        lsl     r0
        sbc     r0, r0
        cp      r0, r25
        brne    5f
        cpi     r19, 0x80       ; -32768: -32767
        cpc     r18, r2
        brne    6f
        ldi     r18, 0x01
        rjmp    6f
5:      ldi     r18, 0xff       ; beyond: +-32767 by the sign
        ldi     r19, 0x7f
        sbrs    r25, 7
        rjmp    6f
        ldi     r18, 0x01
        ldi     r19, 0x80
6:      movw    r4, r18
        ; R1 = D1 + 2 m32(s123 rs, pi/4), R2 = D2 - 2 m32(c123 rs, pi/4)
        ldi     r20, lo8(CTL_PAPER_QUARTER_PI_Q16)
        ldi     r21, hi8(CTL_PAPER_QUARTER_PI_Q16)
        movw    r30, r10
        ldd     r16, Z+T_S123
        ldd     r17, Z+T_S123+1
        rcall   pp_link3
        add     r6, r22
        adc     r7, r23
        adc     r8, r24
        adc     r9, r25
        movw    r30, r10
        ldd     r16, Z+T_C123
        ldd     r17, Z+T_C123+1
        rcall   pp_link3
        sub     r12, r22
        sbc     r13, r23
        sbc     r14, r24
        sbc     r15, r25
        ; sh = ctl_shifts_below_2_15(|R1| | |R2|), x16 = R1 >> sh, y16 = R2 >> sh
        movw    r22, r6
        movw    r24, r8
        rcall   pp_abs
        movw    r16, r22
        movw    r18, r24
        movw    r22, r12
        movw    r24, r14
        rcall   pp_abs
        or      r22, r16
        or      r23, r17
        or      r24, r18
        or      r25, r19
        call    ctl_shifts_below_2_15
        mov     r3, r24
        movw    r22, r6
        movw    r24, r8
        mov     r20, r3
        rcall   pp_asr
        movw    r6, r22         ; x16
        movw    r22, r12
        movw    r24, r14
        mov     r20, r3
        rcall   pp_asr
        movw    r8, r22         ; y16
        pop     r15
        pop     r14
        pop     r13
        pop     r12
        mov     r16, r3         ; n = sh - 6 - e
        subi    r16, 6
        sub     r16, r12
        mov     r12, r16
        ; a = shift(m32(c12 x16 + s12 y16, rec), n), negated for det < 0: x[0] += a, x[1] -= a
        movw    r30, r10
        ldd     r16, Z+T_C12
        ldd     r17, Z+T_C12+1
        movw    r18, r6
        rcall   pp_smac0
        ldd     r16, Z+T_S12
        ldd     r17, Z+T_S12+1
        movw    r18, r8
        rcall   pp_smac
        rcall   pp_scale
        tst     r13
        breq    7f
        rcall   pp_neg
7:      rcall   pp_apply
        ; b = -shift(m32(c1 x16 + s1 y16, rec), n), negated for det < 0: x[1] += b, x[2] -= b
        movw    r30, r10
        ldd     r16, Z+T_C1
        ldd     r17, Z+T_C1+1
        movw    r18, r6
        rcall   pp_smac0
        ldd     r16, Z+T_S1
        ldd     r17, Z+T_S1+1
        movw    r18, r8
        rcall   pp_smac
        rcall   pp_scale
        tst     r13
        brne    8f
        rcall   pp_neg
8:      rcall   pp_apply
        pop     r25             ; damped: returns 1
        clr     r24
        cpse    r25, r2
        inc     r24
        clr     r1
        POP_REGS r2, r3, r4, r5, r6, r7, r8, r9, r10, r11, r12, r13, r14, r15, r16, r17, r28, r29
        ret
        .size   ctl_paper_target, .-ctl_paper_target

; void ctl_fk_pose(const ctl_fk_terms_t *t /* r25:r24 */, ctl_pose_fx_t *y /* r23:r22 */)
; y->x = c1 + c12 + c123, y->y = s1 + s12 + s123 (modulo 2^32: the terms at 0, 8, 16 and 4, 12,
; 20, one pass each), y->th = a123 (at 28).
        .global ctl_fk_pose
        .type   ctl_fk_pose, @function
ctl_fk_pose:
        movw    r30, r24        ; Z = t
        movw    r26, r22        ; X = y
        ldi     r19, 2
1:      ldd     r20, Z+0
        ldd     r21, Z+1
        ldd     r22, Z+2
        ldd     r23, Z+3
        ldd     r0, Z+8
        add     r20, r0
        ldd     r0, Z+9
        adc     r21, r0
        ldd     r0, Z+10
        adc     r22, r0
        ldd     r0, Z+11
        adc     r23, r0
        ldd     r0, Z+16
        add     r20, r0
        ldd     r0, Z+17
        adc     r21, r0
        ldd     r0, Z+18
        adc     r22, r0
        ldd     r0, Z+19
        adc     r23, r0
        st      X+, r20
        st      X+, r21
        st      X+, r22
        st      X+, r23
        adiw    r30, 4
        dec     r19
        brne    1b
        ldd     r20, Z+20       ; a123 (Z at t + 8)
        ldd     r21, Z+21
        ldd     r22, Z+22
        ldd     r23, Z+23
        st      X+, r20
        st      X+, r21
        st      X+, r22
        st      X+, r23
        ret
        .size   ctl_fk_pose, .-ctl_fk_pose

; ctl_sincos_q15(acc, Y + 8, Y + 10), then Y += 4: one configuration pair of ctl_config_fx
cf_pair:
        movw    r20, r28
        subi    r20, lo8(-8)
        sbci    r21, hi8(-8)
        movw    r18, r20
        subi    r18, lo8(-2)
        sbci    r19, hi8(-2)
        call    ctl_sincos_q15
        adiw    r28, 4
        ret

; void ctl_config_fx(const ctl_angle_t a[3] /* r25:r24 */, ctl_config_fx_t *k /* r23:r22 */)
; k->a = a; (s2, c2), (s3, c3), (s23, c23) (at 12 ... 22) = ctl_sincos_q15 of a[1], a[2] and
; a[1] + a[2], each pair 8 bytes after a Y that walks a[1], a[2], a[2] + 4.
        .global ctl_config_fx
        .type   ctl_config_fx, @function
ctl_config_fx:
        push    r28
        push    r29
        movw    r30, r24        ; Z = a
        movw    r28, r22        ; Y = k
        .rept   12              ; k->a = a (unrolled: 36 cycles less than a loop)
        ld      r0, Z+
        st      Y+, r0
        .endr
        sbiw    r28, 8          ; Y = &k->a[1]
        ldd     r22, Y+0
        ldd     r23, Y+1
        ldd     r24, Y+2
        ldd     r25, Y+3
        rcall   cf_pair
        ldd     r22, Y+0        ; a[2]
        ldd     r23, Y+1
        ldd     r24, Y+2
        ldd     r25, Y+3
        rcall   cf_pair
        movw    r26, r28        ; a[1] + a[2] (modulo 2^32), X = &k->a[1]
        sbiw    r26, 8
        ld      r22, X+
        ld      r23, X+
        ld      r24, X+
        ld      r25, X+
        ld      r0, X+
        add     r22, r0
        ld      r0, X+
        adc     r23, r0
        ld      r0, X+
        adc     r24, r0
        ld      r0, X+
        adc     r25, r0
        rcall   cf_pair
        pop     r29
        pop     r28
        ret
        .size   ctl_config_fx, .-ctl_config_fx

; void ctl_wanted_pose(const ctl_pose_fx_t *y /* r25:r24 */, const ctl_pose_fx_t *now /* r23:r22 */,
;                      const ctl_pose_fx_t *next /* r21:r20 */, const uint16_t keep[3] /* r19:r18 */,
;                      ctl_pose_fx_t *w /* r17:r16 */)
; w_i = next_i + ctl_mul_s32_u16(y_i - now_i, keep_i), modulo 2^32, in two passes: the
; differences into w (X = y, Z = now, Y = w), then w_i = next_i + m32(w_i, keep_i) with next
; r15:r14 and keep r17:r16 walked through Z around the product's call, r13 the count. w may be
; y or now, not next.
        .global ctl_wanted_pose
        .type   ctl_wanted_pose, @function
ctl_wanted_pose:
        PUSH_REGS r13, r14, r15, r16, r17, r28, r29
        movw    r26, r24        ; X = y
        movw    r30, r22        ; Z = now
        movw    r28, r16        ; Y = w
        ldi     r25, 3
1:      ld      r22, X+         ; w_i = y_i - now_i
        ld      r0, Z+
        sub     r22, r0
        st      Y+, r22
        ld      r22, X+
        ld      r0, Z+
        sbc     r22, r0
        st      Y+, r22
        ld      r22, X+
        ld      r0, Z+
        sbc     r22, r0
        st      Y+, r22
        ld      r22, X+
        ld      r0, Z+
        sbc     r22, r0
        st      Y+, r22
        dec     r25
        brne    1b
        sbiw    r28, 12
        movw    r14, r20        ; next
        movw    r16, r18        ; keep
        ldi     r18, 3
        mov     r13, r18
2:      ldd     r22, Y+0
        ldd     r23, Y+1
        ldd     r24, Y+2
        ldd     r25, Y+3
        movw    r30, r16
        ld      r20, Z+         ; keep_i
        ld      r21, Z+
        movw    r16, r30
        call    ctl_mul_s32_u16
        movw    r30, r14
        ld      r0, Z+          ; + next_i
        add     r22, r0
        ld      r0, Z+
        adc     r23, r0
        ld      r0, Z+
        adc     r24, r0
        ld      r0, Z+
        adc     r25, r0
        movw    r14, r30
        st      Y+, r22
        st      Y+, r23
        st      Y+, r24
        st      Y+, r25
        dec     r13
        brne    2b
        POP_REGS r13, r14, r15, r16, r17, r28, r29
        ret
        .size   ctl_wanted_pose, .-ctl_wanted_pose
