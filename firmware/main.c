/* The one entry point of both targets: the AVR image and the native build on hal/sim. */
#include "core/app.h"
#include "hal/hal.h"

int main(void) {
  app_init();
  for (;;) {
    app_note_ticks(hal_tick_wait());
    app_step();
  }
}
