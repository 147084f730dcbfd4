/*
 * The lock-step wire protocol between the native firmware (hal/sim's socket backend) and
 * host_sim (the world). A Unix stream socket; every message is
 *     u32 payload length (little-endian) | u8 type | payload
 * and all integers in payloads are little-endian.
 *
 *   firmware -> world  HELLO  u32 magic, u16 version
 *   world -> firmware  WORLD  (the reply to HELLO, then to every TICK)
 *   firmware -> world  TICK   once per control tick, at hal_tick_wait()
 *
 * TICK: u16 duty[6], u16 pwm_freq_hz, u16 tick_rate_hz, u16 uart_rx_cap, u16 n_tx, tx bytes,
 *       u16 n_writes, n_writes x (u8 device index, u16 us into the tick, u8 len, len bytes),
 *       u32 i2c_transactions (count since the previous TICK)
 * WORLD: u64 now_us, u16 ticks_elapsed, u8 quit, u16 n_rx, rx bytes,
 *        u8 n_devices, n_devices x (u8 kind, u8 addr, u8 channel, u8 flags, u16 len, image)
 *
 * The world serves each device as a register image for the whole tick; the backend answers
 * every I2C transaction of that tick locally from the images (no round trip per transaction)
 * and returns what the firmware wrote to each device in the next TICK, where the world's
 * device models act on it (configuration, conversion triggers).
 */
#ifndef EXO_LOCKSTEP_WIRE_H
#define EXO_LOCKSTEP_WIRE_H

#define LOCKSTEP_MAGIC 0x534F5845u /* "EXOS" */
#define LOCKSTEP_VERSION 2u /* 2: this layout; change it only here, with the constants */

#define LOCKSTEP_MSG_HELLO 1u
#define LOCKSTEP_MSG_TICK 2u
#define LOCKSTEP_MSG_WORLD 3u

/* WORLD header: offsets of its fields, then its size (the UART bytes follow it). */
#define LOCKSTEP_WORLD_NOW 0u
#define LOCKSTEP_WORLD_ELAPSED 8u
#define LOCKSTEP_WORLD_QUIT 10u
#define LOCKSTEP_WORLD_N_RX 11u
#define LOCKSTEP_WORLD_HEADER 13u

#define LOCKSTEP_MAX_DEVICES 16u
#define LOCKSTEP_MAX_IMAGE 128u   /* bytes of one device image */
#define LOCKSTEP_MAX_UART 1024u   /* bytes of UART per direction per tick */
#define LOCKSTEP_MAX_WRITES 64u   /* device writes per tick */
#define LOCKSTEP_MAX_WRITE_LEN 32u
#define LOCKSTEP_WRITE_HEADER 4u  /* device index, time offset (2), length */

/* Device kinds: how the backend answers a transaction from the image. */
#define LOCKSTEP_KIND_MUX 1u     /* TCA9548A: one control byte (channel mask), reads it back */
#define LOCKSTEP_KIND_REGFILE 2u /* pointer + auto-increment register file (MPU6050) */
#define LOCKSTEP_KIND_STREAM 3u  /* reads return the image from byte 0 (MPRLS status + data) */

#define LOCKSTEP_CHANNEL_DIRECT 0xFFu /* on the main bus, not behind the multiplexer */

/* Device flags (faults the world injects). */
#define LOCKSTEP_DEV_ABSENT 0x01u    /* address NACK */
#define LOCKSTEP_DEV_DATA_NACK 0x02u /* the device refuses data bytes */
#define LOCKSTEP_DEV_HELD_LOW 0x04u  /* it holds SDA low: while it is routed (its mux channel on,
                                      * or always for a device on the main bus) every
                                      * transaction times out */
/* STREAM devices: any write (a command, e.g. the MPRLS 0xAA 0x00 0x00 conversion start) sets
 * this bit in image byte 0 until the next WORLD: the conversion is in progress. */
#define LOCKSTEP_STREAM_BUSY_BIT 0x20u

#endif /* EXO_LOCKSTEP_WIRE_H */
