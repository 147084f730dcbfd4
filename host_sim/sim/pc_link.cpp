#include "pc_link.hpp"

namespace exo::sim {

PcLink::PcLink() { frame_decoder_init(&dec_); }

void PcLink::receive(const std::vector<uint8_t>& bytes) {
  for (uint8_t b : bytes) {
    if (!frame_byte(b)) {
      on_console_byte(b);
      continue;
    }
    if (b == FRAME_SOF) frame_start_ = receive_calls_;
    if (frame_decoder_push(&dec_, b) != FRAME_OK) continue;
    if (dec_.type == MSG_TELEMETRY && dec_.len == MSG_TELEMETRY_SIZE) {
      ReceivedTelemetry t;
      msg_telemetry_unpack(dec_.payload, &t.msg);
      t.arrival = {t.msg.t_us, frame_start_, receive_calls_};
      telemetry_.push_back(t);
    } else if (dec_.type == MSG_FLOW && dec_.len == MSG_FLOW_SIZE) {
      msg_flow_unpack(dec_.payload, &flow_);
      have_flow_ = true;
    }
  }
  ++receive_calls_;
}

void PcLink::on_console_byte(uint8_t b) {
  if (b != '\n' && b != '\r') {
    if (line_.size() < 512) line_.push_back(char(b));
    return;
  }
  if (line_.empty()) return;
  log_.push_back(line_);
  if (awaiting_ && (line_ == "ok" || line_.rfind("error:", 0) == 0)) {
    reply_ = line_;
    awaiting_ = false;
  }
  line_.clear();
}

std::vector<uint8_t> PcLink::transmit(size_t cap) {
  std::vector<uint8_t> v;
  while (!out_.empty() && v.size() < cap) {
    v.push_back(out_.front());
    out_.pop_front();
  }
  return v;
}

void PcLink::forward(const std::vector<uint8_t>& bytes) { out_.insert(out_.end(), bytes.begin(), bytes.end()); }

void PcLink::send_line(const std::string& line) {
  for (char c : line) out_.push_back(uint8_t(c) & 0x7F);
  out_.push_back('\n');
  log_.push_back("> " + line);
  awaiting_ = true;
  reply_.reset();
}

std::optional<std::string> PcLink::take_reply() {
  auto r = reply_;
  reply_.reset();
  return r;
}

void PcLink::queue_frame(uint8_t type, uint16_t seq, const uint8_t* payload, uint8_t len) {
  uint8_t wire[FRAME_MAX_WIRE];
  const uint16_t n = frame_encode(type, seq, payload, len, wire, sizeof wire);
  out_.insert(out_.end(), wire, wire + n);
}

void PcLink::send_ref_reset() {
  have_flow_ = false;  // wait for the FLOW that answers it
  queue_frame(MSG_REF_RESET, reset_seq_++, nullptr, 0);
}

bool PcLink::try_send_knot(uint16_t seq, const reference_knot_t& k) {
  if (!have_flow_) return false;
  if (uint16_t(seq - flow_.next_seq) >= flow_.free_slots) return false;
  uint8_t payload[MSG_REF_SIZE];
  msg_ref_pack(&k, payload);
  queue_frame(MSG_REF, seq, payload, MSG_REF_SIZE);
  return true;
}

std::vector<ReceivedTelemetry> PcLink::take_telemetry() {
  std::vector<ReceivedTelemetry> t;
  t.swap(telemetry_);
  return t;
}

uint32_t PcLink::frame_errors() const {
  return dec_.count.crc + dec_.count.length + dec_.count.truncated + dec_.count.bad_byte;
}

}  // namespace exo::sim
