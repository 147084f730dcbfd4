#include <gtest/gtest.h>

#include <cmath>

#include "harness.hpp"

extern "C" {
#include "exo_params.h"
#include "link/settings_store.h"
#include "link/settings_table.h"
}

// settings_t has padding: compare what the table holds.
static bool same(const settings_t &a, const settings_t &b) {
  for (uint8_t i = 0; i < settings_table_count(); ++i) {
    const setting_entry_t *e = settings_table_entry(i);
    if (settings_table_get_si(e, &a) != settings_table_get_si(e, &b)) return false;
  }
  return true;
}

TEST(Console, BootBannerAndEepromEmptyMessage) {
  LinkHarness h;
  const std::string t = h.take_text();
  EXPECT_NE(t.find("exo-digit "), std::string::npos) << t;
  EXPECT_NE(t.find("[MSG:EEPROM empty, defaults]"), std::string::npos) << t;
}

TEST(Console, ListsEverySettingWithUnitRangeDefaultAndHelp) {
  LinkHarness h;
  const std::string t = h.cmd("$$");
  for (uint8_t i = 0; i < settings_table_count(); ++i) {
    const setting_entry_t *e = settings_table_entry(i);
    EXPECT_NE(t.find(std::string("$") + e->name + "="), std::string::npos) << e->name;
    EXPECT_NE(t.find(e->help), std::string::npos) << e->name;
  }
  EXPECT_NE(t.find("$p_max_kpa=100 kPa [1..150] (default 100) chamber pressure limit"), std::string::npos) << t;
  EXPECT_EQ(t.substr(t.size() - 4), "ok\r\n");
}

TEST(Console, SetsInConsoleUnitsAndStoresSi) {
  LinkHarness h;
  EXPECT_EQ(h.cmd("$p_max_kpa=80"), "ok\r\n");
  EXPECT_FLOAT_EQ(fake.settings.p_max_pa, 80000.0f);
  EXPECT_EQ(h.cmd("$JOINT_MARGIN_DEG=5.5"), "ok\r\n");
  EXPECT_NEAR(fake.settings.joint_margin_rad, 5.5 * M_PI / 180.0, 1e-6);
  EXPECT_EQ(h.cmd("$kv_y=0.25"), "ok\r\n");
  EXPECT_FLOAT_EQ(fake.settings.kv[1], 0.25f);
  EXPECT_EQ(h.cmd("$kv_y").substr(0, 10), "$kv_y=0.25");
  EXPECT_EQ(h.cmd("  $kv_y = 0.125\t"), "ok\r\n");  // blanks do not count
  EXPECT_FLOAT_EQ(fake.settings.kv[1], 0.125f);
  EXPECT_EQ(fake.settings_written, 4);  // each write told the app (its controller converts now)
}

TEST(Console, OutOfRangeKeepsTheOldValueAndTheCeilingCannotBeRaised) {
  LinkHarness h;
  const settings_t before = fake.settings;
  EXPECT_EQ(h.cmd("$p_max_kpa=150.1"), "error:4 out of range\r\n");
  EXPECT_EQ(h.cmd("$p_max_kpa=1e9"), "error:4 out of range\r\n");
  EXPECT_EQ(h.cmd("$kv_x=-0.1"), "error:4 out of range\r\n");
  EXPECT_EQ(h.cmd("$loop_rate_hz=100.5"), "error:4 out of range\r\n");
  EXPECT_EQ(h.cmd("$i2c_hz=250000"), "error:9 invalid\r\n");
  EXPECT_EQ(h.cmd("$loop_rate_hz=500"), "error:9 invalid\r\n");  // the I2C bus cannot keep up
  EXPECT_TRUE(same(before, fake.settings));
  EXPECT_EQ(h.cmd("$valve_duty_max=0.5"), "ok\r\n");
  EXPECT_EQ(h.cmd("$valve_duty_min=0.6"), "error:9 invalid\r\n");  // above duty_max
  EXPECT_FLOAT_EQ(fake.settings.valve_duty_min, before.valve_duty_min);
  EXPECT_EQ(fake.settings_written, 1);  // only the write that was taken
}

TEST(Console, BadNumbersAndUnknownNames) {
  LinkHarness h;
  const settings_t before = fake.settings;
  for (const char *v : {"", "abc", "1.2.3", "nan", "inf", "1e", "--1", "0x10", "1,2", "1e99"})
    EXPECT_EQ(h.cmd(std::string("$kv_x=") + v), "error:2 bad number\r\n") << v;
  EXPECT_EQ(h.cmd("$nope=1"), "error:3 unknown setting\r\n");
  EXPECT_EQ(h.cmd("$nope"), "error:1 unknown command\r\n");
  EXPECT_EQ(h.cmd("hello"), "error:1 unknown command\r\n");
  EXPECT_TRUE(same(before, fake.settings));
}

TEST(Console, AppCommandsAndRefusal) {
  LinkHarness h;
  EXPECT_EQ(h.cmd("$run"), "ok\r\n");
  EXPECT_EQ(fake.commands[APP_CMD_RUN], 1);
  EXPECT_EQ(h.cmd("$idle"), "ok\r\n");
  EXPECT_EQ(h.cmd("$zero"), "ok\r\n");
  EXPECT_EQ(h.cmd("$cal"), "ok\r\n");
  EXPECT_EQ(h.cmd("$clear"), "ok\r\n");
  EXPECT_EQ(fake.commands[APP_CMD_ZERO] + fake.commands[APP_CMD_CALIBRATE] + fake.commands[APP_CMD_CLEAR], 3);
  fake.refuse = true;
  EXPECT_EQ(h.cmd("$run"), "error:6 refused\r\n");
}

TEST(Console, BusyWhileRunning) {
  LinkHarness h;
  h.cmd("$run");
  EXPECT_EQ(h.cmd("$save"), "error:7 busy\r\n");
  EXPECT_EQ(h.cmd("$defaults"), "error:7 busy\r\n");
  EXPECT_EQ(h.cmd("$loop_rate_hz=200"), "error:7 busy\r\n");
  EXPECT_EQ(h.cmd("$kv_x=0.3"), "ok\r\n");  // gains are live
}

TEST(Console, RealTimeBytesActMidLineWithoutDisturbingIt) {
  LinkHarness h;
  h.cmd("$run");
  h.send("$kv_");
  h.tick();
  h.send("!");
  h.tick();
  EXPECT_EQ(fake.commands[APP_CMD_STOP], 1);
  EXPECT_EQ(fake.status.state, APP_IDLE);
  h.send("~");
  h.tick();
  EXPECT_EQ(fake.commands[APP_CMD_RESUME], 1);
  EXPECT_EQ(h.cmd("x=0.125"), "ok\r\n");
  EXPECT_FLOAT_EQ(fake.settings.kv[0], 0.125f);
}

TEST(Console, StatusReport) {
  LinkHarness h;
  fake.status.q[0] = float(M_PI / 2);
  fake.status.p_pa[2] = 12345.0f;
  fake.status.t_us = 1500000;
  h.take_text();
  h.send("?");
  h.tick();
  const std::string t = h.take_text();
  EXPECT_EQ(t.rfind("<Idle|t:1.5|q_deg:90,0,0|q_d_deg:0,0,0|p_kpa:0,0,12.3|fault:0|ref:64,0,0|loop_us:0>", 0), 0u) << t;
}

TEST(Console, InfoNamesVersionBuildAndParameterHash) {
  LinkHarness h;
  const std::string t = h.cmd("$info");
  EXPECT_NE(t.find("[VER:"), std::string::npos);
  EXPECT_NE(t.find(" link 1]"), std::string::npos);
  EXPECT_NE(t.find("[BUILD:"), std::string::npos);
  EXPECT_NE(t.find(std::string("[PARAMS:") + EXO_PARAMS_HASH + "]"), std::string::npos);
  EXPECT_NE(t.find("[REFBUF:64]"), std::string::npos);
}

TEST(Console, OverlongLineIsRejectedOnceAndTheNextLineWorks) {
  LinkHarness h;
  h.send(std::string(10000, 'a'));
  h.tick(60);
  EXPECT_EQ(h.cmd(""), "error:5 line too long\r\n");  // the reply comes at the line's end
  EXPECT_EQ(h.cmd("$kv_x=0.75"), "ok\r\n");
  EXPECT_FLOAT_EQ(fake.settings.kv[0], 0.75f);
}

TEST(Console, NulAndControlBytesAreIgnored) {
  LinkHarness h;
  EXPECT_EQ(h.cmd(std::string("$kv\0_x\x01=0\x1b.5", 13)), "ok\r\n");
  EXPECT_FLOAT_EQ(fake.settings.kv[0], 0.5f);
  EXPECT_EQ(h.cmd("$kv_x=0.7\b\b.6"), "ok\r\n");  // backspace edits
  EXPECT_FLOAT_EQ(fake.settings.kv[0], 0.6f);
}

TEST(Console, LongReplyTrickledThroughASmallTxRing) {
  LinkHarness h;
  h.take_text();
  h.send("$$\n");
  std::string all;
  for (int i = 0; i < 400 && all.find("ok\r\n") == std::string::npos; ++i) {
    link_poll();
    fake.tx_free = 16;  // the UART sends 16 bytes per tick only
    // collect via a fresh harness-less path: the tx buffer is append-only
    all.assign(reinterpret_cast<char *>(fake.tx), fake.tx_len);
  }
  EXPECT_NE(all.find("ok\r\n"), std::string::npos);
  EXPECT_NE(all.find("$joint_margin_deg="), std::string::npos);
  EXPECT_NE(all.find("$loop_rate_hz="), std::string::npos);
}

TEST(Eeprom, SaveThenPowerCycleReadsTheSettingsBack) {
  {
    LinkHarness h;
    EXPECT_EQ(h.cmd("$kv_theta=0.9"), "ok\r\n");
    EXPECT_EQ(h.cmd("$p_max_kpa=120"), "ok\r\n");
    EXPECT_EQ(h.cmd("$save"), "ok\r\n");
    EXPECT_GT(fake.eeprom_writes, 0u);
  }
  LinkHarness h2(false);
  EXPECT_NE(h2.take_text().find("[MSG:settings loaded from EEPROM]"), std::string::npos);
  EXPECT_FLOAT_EQ(fake.settings.kv[2], 0.9f);
  EXPECT_FLOAT_EQ(fake.settings.p_max_pa, 120000.0f);
  // saving the same again writes nothing
  const uint32_t writes = fake.eeprom_writes;
  EXPECT_EQ(h2.cmd("$save"), "ok\r\n");
  EXPECT_EQ(fake.eeprom_writes, writes);
}

TEST(Eeprom, AWriteThatDoesNotReadBackIsAnError) {
  LinkHarness h;
  fake.eeprom_broken = true;
  EXPECT_EQ(h.cmd("$save"), "error:8 eeprom\r\n");
}

TEST(Eeprom, SaveWritesAtMostOneBytePerTick) {
  LinkHarness h;
  h.send("$save\n");
  uint32_t last = fake.eeprom_writes;
  for (int i = 0; i < 300; ++i) {
    h.tick();
    EXPECT_LE(fake.eeprom_writes - last, 1u);
    last = fake.eeprom_writes;
  }
  EXPECT_NE(h.take_text().find("ok\r\n"), std::string::npos);
}

TEST(Eeprom, CorruptOrOldImagesGiveDefaultsAndAMessage) {
  settings_t defaults;
  settings_defaults(&defaults);
  struct Case {
    int byte;
    const char *msg;
  } cases[] = {{0, "EEPROM empty"}, {2, "EEPROM old layout"}, {5, "EEPROM old layout"}, {20, "EEPROM corrupt"}};
  for (const Case &c : cases) {
    {
      LinkHarness h;
      h.cmd("$kv_x=0.9");
      ASSERT_EQ(h.cmd("$save"), "ok\r\n");
    }
    fake.eeprom[c.byte] ^= 0x5A;
    LinkHarness h(false);
    EXPECT_NE(h.take_text().find(std::string("[MSG:") + c.msg), std::string::npos) << c.byte;
    EXPECT_TRUE(same(defaults, fake.settings)) << c.byte;
  }
}

TEST(Eeprom, ValidCrcButOutOfRangeValueIsCorrupt) {
  settings_t s;
  settings_defaults(&s);
  s.p_max_pa = 1.0e6f;  // above the ceiling: the console can never write this
  uint8_t img[SETTINGS_STORE_MAX];
  const uint16_t n = settings_store_image(&s, img);
  memcpy(fake.eeprom, img, n);
  fake_power_cycle();
  settings_t loaded;
  EXPECT_EQ(settings_store_load(&loaded), STORE_CORRUPT);
  settings_t defaults;
  settings_defaults(&defaults);
  EXPECT_TRUE(same(defaults, loaded));
}
