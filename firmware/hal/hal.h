/*
 * The hardware abstraction contract. The portable core (core/, control/, link/) and the
 * drivers (drivers/) see the hardware only through these functions. One implementation per
 * target, chosen at link time:
 *   hal/avr  the ATmega2560 (registers, interrupts)
 *   hal/sim  the native build (served by host_sim, or by an in-process bench in tests)
 *
 * Rules every implementation keeps:
 *   - no call blocks longer than its documented bound (I2C: the timeout below);
 *   - hal_init() leaves every valve channel at 0 % duty, so the valve driver can then put the
 *     exhaust valves open (the safe state) before anything else runs;
 *   - SI units at the interface (Hz, µs); duty in units of 0.01 % (0..10000).
 */
#ifndef EXO_HAL_H
#define EXO_HAL_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- board ------------------------------------------------------------------------------ */

typedef enum {
  HAL_RESET_POWER_ON = 0,
  HAL_RESET_EXTERNAL,
  HAL_RESET_BROWN_OUT,
  HAL_RESET_WATCHDOG,
} hal_reset_cause_t;

/* Initialises clocks, pins (valves off), LED; enables the watchdog. Call first. */
void hal_init(void);
/* Why the MCU last reset, as seen at hal_init(). */
hal_reset_cause_t hal_reset_cause(void);
void hal_watchdog_kick(void);
void hal_led_set(bool on);

/* Critical sections: nestable, ISR-safe. */
typedef uint8_t hal_irq_state_t;
hal_irq_state_t hal_critical_enter(void);
void hal_critical_exit(hal_irq_state_t saved);

/* ---- time --------------------------------------------------------------------------------- */

/* Monotonic microseconds since hal_init(); wraps after 2^32 µs (71 min): compare by
 * subtraction. */
uint32_t hal_micros(void);
/* Starts the fixed-rate control tick (rate_hz 50..500). */
void hal_tick_start(uint16_t rate_hz);
/* Waits (sleeping, on the AVR) for the next control tick. Returns the number of ticks that
 * elapsed since the previous call: 1 when the loop kept up, > 1 after an overrun. On the sim
 * this is the lock-step point where the host advances virtual time. */
uint16_t hal_tick_wait(void);

/* ---- I2C master (TWI) --------------------------------------------------------------------- */

typedef enum {
  HAL_I2C_OK = 0,
  HAL_I2C_ADDR_NACK,   /* no device acknowledged the address */
  HAL_I2C_DATA_NACK,   /* the device refused a data byte */
  HAL_I2C_BUS_ERROR,   /* bus error or arbitration lost */
  HAL_I2C_TIMEOUT,     /* the transaction did not finish in HAL_I2C_TIMEOUT_US */
} hal_i2c_status_t;

/* Upper bound on one transaction; also the bound on every I2C call. */
#define HAL_I2C_TIMEOUT_US 2000u

void hal_i2c_init(uint32_t bus_hz); /* 100000 or 400000 */
/* Write wlen bytes then (repeated START) read rlen bytes; either length may be 0 (not both).
 * addr is the 7-bit address. */
hal_i2c_status_t hal_i2c_transfer(uint8_t addr, const uint8_t *wbuf, uint8_t wlen, uint8_t *rbuf,
                                  uint8_t rlen);
/* Queued transactions: the bus works through a list while the caller does other work.
 * hal/avr runs it from the TWI interrupt; hal/sim runs it at once, inside hal_i2c_submit. */
#define HAL_I2C_PENDING 0xFFu /* status of a transaction not finished (or not run) */
#define HAL_I2C_SKIPPED 0xFEu /* status of a transaction its skip_mask left out */
typedef struct {
  uint8_t addr;         /* 7-bit */
  const uint8_t *wbuf;  /* written first (wlen bytes), then a repeated START if rlen > 0 */
  uint8_t wlen;
  uint8_t *rbuf;        /* rlen bytes read; the buffer is written while the list runs */
  uint8_t rlen;
  uint8_t status;       /* hal_i2c_status_t once done, HAL_I2C_PENDING before */
  /* 0: always runs. Else it runs only if the first byte the transaction before it read has
   * none of these bits set (a command that depends on a status just read, such as the next
   * conversion after a finished one); if not, it is HAL_I2C_SKIPPED and the list goes on.
   * The transaction before it must read (rlen > 0) and have no skip_mask itself. */
  uint8_t skip_mask;
} hal_i2c_txn_t;
/* Starts the transactions of `list` in order (each bounded by HAL_I2C_TIMEOUT_US from its own
 * START); the list stops at the first failure, the rest stay HAL_I2C_PENDING. The list and
 * its buffers must stay untouched until hal_i2c_wait() returns. false (nothing started): a
 * list is still running, count is 0, or an entry is invalid (as for hal_i2c_transfer, or a
 * skip_mask without a reading transaction before it). */
bool hal_i2c_submit(hal_i2c_txn_t *list, uint8_t count);
/* true while a submitted list is on the bus. */
bool hal_i2c_busy(void);
/* Waits (sleeping, on the AVR) until the first n transactions of the submitted list are no
 * longer pending (done or skipped), or the list ended before them; the rest may still run.
 * Returns how many of the list's transactions, from the first, finished OK (or skipped) so
 * far. A timeout releases the peripheral: the caller recovers the bus (hal_i2c_recover). */
uint8_t hal_i2c_wait_first(uint8_t n);
/* hal_i2c_wait_first for the whole list: waits until it ended. */
uint8_t hal_i2c_wait(void);
/* Frees a bus held low (nine SCL pulses, STOP) and re-initialises the peripheral. */
void hal_i2c_recover(void);

/* ---- UART (the serial console / link) ----------------------------------------------------- */

void hal_uart_init(uint32_t baud);
/* Non-blocking: 1 and the byte when one is waiting, else 0. */
uint8_t hal_uart_getc(uint8_t *byte);
/* Non-blocking, without a copy: the received bytes waiting in one contiguous run of the
 * receive buffer (*data: the oldest); 0 when none. They stay there until consumed. */
uint16_t hal_uart_rx_peek(const uint8_t **data);
/* Drops the n oldest received bytes (n <= what hal_uart_rx_peek returned). */
void hal_uart_rx_consume(uint16_t n);
/* Non-blocking: queues up to len bytes, returns how many were queued. */
uint16_t hal_uart_write(const uint8_t *data, uint16_t len);
uint16_t hal_uart_tx_free(void);

/* ---- valve PWM ---------------------------------------------------------------------------- */

#define HAL_PWM_CHANNELS 6 /* 0..2 inflate (3-way) MCP, PIP, DIP; 3..5 exhaust (2-way) */
#define HAL_PWM_DUTY_FULL 10000u /* duty unit: 0.01 % */

void hal_pwm_init(uint16_t freq_hz); /* 10..100 Hz */
/* duty 0..HAL_PWM_DUTY_FULL; 0 and FULL are exact (pin held low / high) and act at once; any
 * other duty takes effect at the next PWM period on the board (double-buffered compare). */
void hal_pwm_set(uint8_t channel, uint16_t duty);
/* Where in the PWM period (µs since it began, the same phase on every channel) a duty written
 * now takes effect: on the board the timer's count now; on the sim the tick's start (host_sim
 * applies a tick's duties from there). The valve modulator decides a period's pulses at the last
 * tick before it starts. */
uint32_t hal_pwm_phase_us(void);

/* ---- EEPROM ------------------------------------------------------------------------------- */

#define HAL_EEPROM_SIZE 4096u
void hal_eeprom_read(uint16_t addr, void *dst, uint16_t len);
/* Blocking until written (about 3.4 ms per byte on the AVR): use outside the control loop. */
void hal_eeprom_write(uint16_t addr, const void *src, uint16_t len);

#ifdef __cplusplus
}
#endif

#endif /* EXO_HAL_H */
