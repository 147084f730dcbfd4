/*
 * What a sensor driver call reports. The first values are the HAL's I2C codes, so a bus error
 * passes through unchanged; the rest are found by the drivers. The supervisor turns
 * (status, sensor index) into a fault reason code (core/supervisor.h).
 */
#ifndef EXO_SENSOR_STATUS_H
#define EXO_SENSOR_STATUS_H

#include "hal/hal.h"

typedef enum {
  SENSOR_OK = HAL_I2C_OK,
  SENSOR_ADDR_NACK = HAL_I2C_ADDR_NACK,
  SENSOR_DATA_NACK = HAL_I2C_DATA_NACK,
  SENSOR_BUS_ERROR = HAL_I2C_BUS_ERROR,
  SENSOR_TIMEOUT = HAL_I2C_TIMEOUT,
  SENSOR_ID_MISMATCH,  /* WHO_AM_I or a read-back did not match */
  SENSOR_FROZEN,       /* the same output too many reads in a row */
  SENSOR_INTEGRITY,    /* MPRLS memory integrity failed */
  SENSOR_SATURATION,   /* MPRLS math saturation */
  SENSOR_NOT_POWERED,  /* MPRLS status without its power bit */
  SENSOR_BUSY,         /* MPRLS conversion not finished: not a fault unless it persists */
  SENSOR_STATUS_COUNT
} sensor_status_t;

#endif /* EXO_SENSOR_STATUS_H */
