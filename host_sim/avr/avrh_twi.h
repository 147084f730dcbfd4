/*
 * The ATmega2560 TWI as a bus master talking to host-side I2C targets. The harness is the
 * I2C slave on simavr's TWI IRQs: it answers each address and data byte the firmware's master
 * sends by calling an avrh_i2c_bus_t (the bench models, or a test fake).
 *
 * simavr 1.6 workarounds, inside the harness only (the firmware stays stock):
 *  1. SLA+W ACK reads as 0x28 (data ACK) instead of 0x18, and SLA+W NACK as 0x30 instead of
 *     0x20: a read handler on TWSR reports the address-phase codes while the last thing sent
 *     was an SLA+W and no data byte has followed.
 *  2. Writing 1 to TWINT does not clear it (TWINT is declared 'sticky' on the ATmega2560), so a
 *     polled master would read stale status: a second write handler on TWCR, run after
 *     simavr's own, clears TWINT whenever the firmware writes it as 1; simavr sets it again
 *     when the next bus state is reached.
 * A stuck bus (a target holding SDA low) is shown by a read handler on TWCR that hides
 * TWINT until the firmware gives up (STOP, or TWEN cleared for a bus recovery), so the
 * firmware's own timeout is what ends the transfer, as on the board.
 *
 * Bus timing: simavr 1.6 times every byte at 1 µs per bit (a 1 MHz bus) whatever TWBR says,
 * and completes START and SLA+W at once. The same TWCR read handler hides TWINT until the
 * action would have finished at the bit rate TWBR/TWPS select (SCL = F_CPU / (16 + 2 TWBR
 * 4^TWPS)): one bit time for a START, nine for an address or data byte. A polled master then
 * waits as long as on the board. simavr's own timer that sets the next status and raises the
 * TWI interrupt is moved to the same end (and dropped on a stuck bus), so an interrupt-driven
 * master is woken when the board would wake it.
 */
#ifndef AVRH_TWI_H
#define AVRH_TWI_H

#include <stdbool.h>
#include <stdint.h>

#include <sim_avr.h>
#include <sim_irq.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  AVRH_I2C_NACK = 0,
  AVRH_I2C_ACK = 1,
  AVRH_I2C_STUCK = 2, /* SDA held low: the transfer never completes, TWINT stays 0 */
} avrh_i2c_answer_t;

/* A byte-level I2C bus of targets. Each call happens at the current simulated time. */
typedef struct {
  void *ctx;
  /* Address phase (START or repeated START + address). */
  avrh_i2c_answer_t (*start)(void *ctx, uint8_t addr7, bool read);
  /* Master writes a byte: true = ACK. */
  bool (*write)(void *ctx, uint8_t byte);
  /* Master reads a byte; ack = the master will ACK it (more bytes follow). */
  uint8_t (*read)(void *ctx, bool ack);
  void (*stop)(void *ctx);
} avrh_i2c_bus_t;

typedef struct {
  uint64_t starts, addr_nacks, bytes_written, bytes_read, stops;
  uint64_t twsr_fixups, twint_clears, stuck_reads, retimed;
} avrh_twi_stats_t;

typedef struct {
  avr_t *avr;
  avrh_i2c_bus_t bus;
  avr_irq_t *irq_in;   /* harness -> TWI module */
  avr_irq_t *irq_out;  /* TWI module -> harness */
  bool addr_write_phase; /* SLA+W sent, no data byte yet: the workaround-1 window */
  bool started;     /* an address went out since the last STOP */
  bool in_transfer; /* ... and a target ACKed it */
  bool stuck;       /* a target holds SDA low: TWINT hidden */
  uint64_t busy_until; /* cycle at which the current bus action ends at the TWBR bit rate */
  bool twint_owed;     /* simavr's TWINT was hidden from a read before busy_until */
  void *module;        /* simavr's TWI module (avr_twi_t): its state timer is retimed */
  avrh_twi_stats_t stats;
} avrh_twi_t;

/* Call after avr_init() (and after simavr's TWI module registered its handlers). Without
 * the workarounds the TWI behaves as stock simavr 1.6 (for tests that show the bugs). */
void avrh_twi_attach(avrh_twi_t *t, avr_t *avr, const avrh_i2c_bus_t *bus, bool workarounds);
/* Core cycles per SCL period for the TWBR and prescaler the firmware set. */
uint32_t avrh_twi_bit_cycles(const avr_t *avr);

#ifdef __cplusplus
}
#endif

#endif /* AVRH_TWI_H */
