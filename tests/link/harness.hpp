// Drives the link's sources over the fakes: bytes in, ticks, text and frames out.
#pragma once

#include <cstring>
#include <string>
#include <vector>

extern "C" {
#include "fakes/fake.h"
#include "link/frame.h"
#include "link/link.h"
#include "link/messages.h"
}

struct SentFrame {
  uint8_t type;
  uint16_t seq;
  std::vector<uint8_t> payload;
};

class LinkHarness {
 public:
  explicit LinkHarness(bool erase = true) {
    if (erase)
      fake_reset();
    else
      fake_power_cycle();
    frame_decoder_init(&dec_);
    link_init();
    tick();
  }

  void send(const std::string &s) { fake_rx(reinterpret_cast<const uint8_t *>(s.data()), uint32_t(s.size())); }
  void send(const std::vector<uint8_t> &b) { fake_rx(b.data(), uint32_t(b.size())); }

  void tick(int n = 1) {
    for (int i = 0; i < n; ++i) {
      link_poll();
      fake_tx_drain();
      collect();
    }
  }

  // Sends a line and ticks until its reply (ok / error) arrives; returns the text since.
  std::string cmd(const std::string &line, int max_ticks = 200) {
    text_.clear();
    send(line + "\n");
    for (int i = 0; i < max_ticks; ++i) {
      tick();
      if (final_reply()) break;
    }
    return text_;
  }

  std::string take_text() {
    std::string t = text_;
    text_.clear();
    return t;
  }
  std::vector<SentFrame> take_frames() {
    auto f = frames_;
    frames_.clear();
    return f;
  }

 private:
  bool final_reply() const {
    return text_.find("ok\r\n") != std::string::npos || text_.find("error:") != std::string::npos;
  }
  void collect() {
    for (; seen_ < fake.tx_len; ++seen_) {
      const uint8_t b = fake.tx[seen_];
      if (!frame_byte(b)) {
        text_ += char(b);
      } else if (frame_decoder_push(&dec_, b) == FRAME_OK) {
        frames_.push_back({dec_.type, dec_.seq, std::vector<uint8_t>(dec_.payload, dec_.payload + dec_.len)});
      }
    }
    if (fake.tx_len > FAKE_TX_SIZE / 2) {  // keep room: forget what was already read
      fake.tx_len = 0;
      seen_ = 0;
    }
  }
  frame_decoder_t dec_;
  uint32_t seen_ = 0;
  std::string text_;
  std::vector<SentFrame> frames_;
};
