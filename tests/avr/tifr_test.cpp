// simavr 1.6's TIFRn writes and the harness' write-1-to-clear wrapper (avrh_tifr.h): the image
// clears OCF5B in the TWI vector while a Timer5 overflow may be pending.
#include <gtest/gtest.h>

#include <cstring>

extern "C" {
#include <avr_timer.h>
#include <sim_avr.h>
#include <sim_interrupts.h>
#include <sim_regbit.h>

#include "avrh_tifr.h"
}

namespace {

constexpr avr_io_addr_t kTifr5 = 0x3A, kTimsk5 = 0x73;  // ATmega2560 data space
constexpr uint8_t kTov5 = 1u << 0, kOcf5b = 1u << 2;

struct Core {
  avr_t *avr = nullptr;
  avr_timer_t *timer5 = nullptr;
  Core() {
    avr = avr_make_mcu_by_name("atmega2560");
    if (!avr || avr_init(avr) != 0)
      return;
    for (avr_io_t *io = avr->io_port; io; io = io->next) {
      auto *t = reinterpret_cast<avr_timer_t *>(io);
      if (io->kind && std::strcmp(io->kind, "timer") == 0 && t->name == '5')
        timer5 = t;
    }
    avr->data[kTimsk5] = kTov5 | kOcf5b;  // TOIE5, OCIE5B: both vectors enabled, I clear
  }
  ~Core() {
    if (avr)
      avr_terminate(avr);
  }
  void write_tifr5(uint8_t v) {
    auto &w = avr->io[AVR_DATA_TO_IO(kTifr5)].w;
    w.c(avr, kTifr5, v, w.param);
  }
  bool flag(const avr_int_vector_t &v) { return avr_regbit_get(avr, v.raised) != 0; }
};

TEST(TimerFlags, StockSimavrClearsAPendingOverflowWhenAnotherFlagIsCleared) {
  Core c;
  ASSERT_NE(c.timer5, nullptr);
  avr_raise_interrupt(c.avr, &c.timer5->overflow);
  avr_raise_interrupt(c.avr, &c.timer5->comp[AVR_TIMER_COMPB].interrupt);
  c.write_tifr5(kOcf5b);
  EXPECT_FALSE(c.flag(c.timer5->comp[AVR_TIMER_COMPB].interrupt));
  EXPECT_FALSE(c.flag(c.timer5->overflow));  // the bug: TOV5 was not written 1
}

TEST(TimerFlags, WrappedTifrClearsOnlyTheFlagsWrittenOne) {
  Core c;
  ASSERT_NE(c.timer5, nullptr);
  EXPECT_GE(avrh_tifr_attach(c.avr), 6u);  // Timer0..5
  avr_raise_interrupt(c.avr, &c.timer5->overflow);
  avr_raise_interrupt(c.avr, &c.timer5->comp[AVR_TIMER_COMPB].interrupt);
  c.write_tifr5(kOcf5b);
  EXPECT_FALSE(c.flag(c.timer5->comp[AVR_TIMER_COMPB].interrupt));
  EXPECT_TRUE(c.flag(c.timer5->overflow));
  EXPECT_TRUE(avr_has_pending_interrupts(c.avr));  // the overflow vector still runs
  c.write_tifr5(kTov5);
  EXPECT_FALSE(c.flag(c.timer5->overflow));
}

}  // namespace
