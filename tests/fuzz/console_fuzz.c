/*
 * libFuzzer target: whatever arrives on the serial line (console text, real-time bytes, frames,
 * garbage), the link never crashes, never overruns a buffer, answers within bounded ticks, and
 * leaves the settings valid (in range and consistent). Build and run: make fuzz.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "fakes/fake.h"
#include "link/link.h"
#include "link/settings_table.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > 8192) return 0;
  fake_reset();
  /* the first byte picks an EEPROM state: erased, or the input's tail as a raw image */
  if (size > 0 && (data[0] & 1u)) {
    size_t n = size > 128 ? 128 : size;
    for (size_t i = 0; i < n; ++i) fake.eeprom[i] = data[size - n + i];
  }
  link_init();
  if (!settings_table_valid(app_settings())) abort(); /* loaded or defaults: never garbage */
  /* feed in chunks, with a UART that drains a varying amount per tick */
  size_t at = 0;
  uint32_t tick = 0;
  while (at < size) {
    size_t chunk = 1u + (data[at] % 64u);
    if (chunk > size - at) chunk = size - at;
    fake_rx(data + at, (uint32_t)chunk);
    at += chunk;
    link_poll();
    fake.tx_free = (uint16_t)(tick % 3u == 0u ? 512u : 37u * (tick % 5u));
    fake.tx_len = 0;
    reference_knot_t k;
    fake_ref_pop(&k);
    if (data[at - 1] == 'R') fake.status.state = APP_RUN; /* exercise the running paths */
    if (data[at - 1] == 'I') fake.status.state = APP_IDLE;
    ++tick;
    if (!settings_table_valid(app_settings())) abort();
  }
  /* the link drains what is left within a bounded number of ticks */
  for (int i = 0; i < 2000 && fake.rx_head != fake.rx_len; ++i) {
    fake.tx_free = 512;
    fake.tx_len = 0;
    link_poll();
  }
  if (fake.rx_head != fake.rx_len) abort(); /* stuck: the console stopped taking input */
  if (!settings_table_valid(app_settings())) abort();
  return 0;
}
