#include "link/crc16.h"

/* Byte-wise without a table: with x = the register's top byte XOR the data byte, folded once
 * (x ^= x >> 4), the eight shift-and-XOR steps of poly 0x1021 come to
 * crc = (crc << 8) ^ (x << 12) ^ (x << 5) ^ x. Written on bytes, as the AVR works: about 20
 * cycles a byte, as many as the 512-byte table it replaces took (two LPM and the index). */
uint16_t crc16_update(uint16_t crc, const uint8_t *data, uint16_t len) {
  uint8_t hi = (uint8_t)(crc >> 8), lo = (uint8_t)crc;
  for (uint16_t i = 0; i < len; ++i) {
    uint8_t x = (uint8_t)(hi ^ data[i]);
    x ^= (uint8_t)(x >> 4);
    hi = (uint8_t)(lo ^ (uint8_t)(x << 4) ^ (uint8_t)(x >> 3));
    lo = (uint8_t)((uint8_t)(x << 5) ^ x);
  }
  return (uint16_t)(((uint16_t)hi << 8) | lo);
}

uint16_t crc16(const uint8_t *data, uint16_t len) { return crc16_update(CRC16_INIT, data, len); }
