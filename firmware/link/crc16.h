/*
 * CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final XOR): the check value
 * of "123456789" is 0x29B1. Used by the link's frames and by the EEPROM settings image.
 */
#ifndef EXO_CRC16_H
#define EXO_CRC16_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CRC16_INIT 0xFFFFu

/* Continues a CRC over len more bytes; start with crc = CRC16_INIT. */
uint16_t crc16_update(uint16_t crc, const uint8_t *data, uint16_t len);
uint16_t crc16(const uint8_t *data, uint16_t len);

#ifdef __cplusplus
}
#endif

#endif /* EXO_CRC16_H */
