#include "can/can_error_frame.hpp"

#include <array>
#include <span>

namespace rrf::hw {
namespace {

// Appends to a fixed buffer, truncating; never allocates.
class TextOut {
 public:
  TextOut(char* out, std::size_t cap) noexcept : out_(out), cap_(cap) {
    if (cap_ > 0) out_[0] = '\0';
  }
  void put(const char* s) noexcept {
    for (; *s != '\0'; ++s) putChar(*s);
  }
  void putChar(char c) noexcept {
    if (cap_ == 0 || len_ + 1 >= cap_) return;
    out_[len_++] = c;
    out_[len_] = '\0';
  }
  void putHexByte(std::uint8_t b) noexcept {
    constexpr char kHex[] = "0123456789ABCDEF";
    put("0x");
    putChar(kHex[b >> 4]);
    putChar(kHex[b & 0xF]);
  }
  void putDecimal(unsigned v) noexcept {
    char digits[12];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && n < 12);
    while (n > 0) putChar(digits[--n]);
  }
  // Separates clauses: "; " between classes, ", " between details of one class.
  void clause(const char* s) noexcept {
    if (len_ > 0) put("; ");
    put(s);
  }
  std::size_t length() const noexcept { return len_; }

 private:
  char* out_;
  std::size_t cap_;
  std::size_t len_ = 0;
};

struct BitName {
  std::uint8_t bit;
  const char* name;
};

void putBits(TextOut& t, std::uint8_t value, std::span<const BitName> names) noexcept {
  bool first = true;
  for (const BitName& n : names) {
    if ((value & n.bit) == 0) continue;
    t.put(first ? " " : ", ");
    t.put(n.name);
    first = false;
  }
  if (first) t.put(" unspecified");
}

constexpr std::array<BitName, 7> kCrtlBits{{{can_err::kCrtlRxOverflow, "RX buffer overflow"},
                                            {can_err::kCrtlTxOverflow, "TX buffer overflow"},
                                            {can_err::kCrtlRxWarning, "RX warning"},
                                            {can_err::kCrtlTxWarning, "TX warning"},
                                            {can_err::kCrtlRxPassive, "RX passive"},
                                            {can_err::kCrtlTxPassive, "TX passive"},
                                            {can_err::kCrtlActive, "back to error-active"}}};

constexpr std::array<BitName, 8> kProtBits{{{can_err::kProtBit, "single bit error"},
                                            {can_err::kProtForm, "frame format error"},
                                            {can_err::kProtStuff, "bit stuffing error"},
                                            {can_err::kProtBit0, "cannot send dominant bit"},
                                            {can_err::kProtBit1, "cannot send recessive bit"},
                                            {can_err::kProtOverload, "bus overload"},
                                            {can_err::kProtActive, "active error announcement"},
                                            {can_err::kProtTx, "on transmission"}}};

}  // namespace

CanFrame makeErrorFrame(std::uint32_t classes, std::uint8_t controller, std::uint8_t prot_type) noexcept {
  CanFrame f;
  f.id = classes & can_err::kClassMask;
  f.flags = CanFrame::kError;
  f.len = 8;
  f.data[1] = controller;
  f.data[2] = prot_type;
  return f;
}

BusState busStateAfter(BusState current, const CanFrame& err) noexcept {
  if (!err.isError()) return current;
  if ((err.id & can_err::kBusOff) != 0) return BusState::BusOff;
  if ((err.id & can_err::kRestarted) != 0) return BusState::Active;
  if ((err.id & can_err::kCrtl) != 0) {
    const std::uint8_t c = err.data[1];
    if ((c & (can_err::kCrtlTxPassive | can_err::kCrtlRxPassive)) != 0) return BusState::Passive;
    if ((c & (can_err::kCrtlTxWarning | can_err::kCrtlRxWarning)) != 0) return BusState::Warning;
    if ((c & can_err::kCrtlActive) != 0) return BusState::Active;
  }
  return current;
}

std::size_t describeErrorFrame(const CanFrame& err, char* out, std::size_t cap) noexcept {
  TextOut t(out, cap);
  if (!err.isError()) {
    t.put("not an error frame");
    return t.length();
  }
  const std::uint32_t c = err.id & can_err::kClassMask;
  if ((c & can_err::kBusOff) != 0) t.clause("bus-off");
  if ((c & can_err::kRestarted) != 0) t.clause("controller restarted");
  if ((c & can_err::kCrtl) != 0) {
    t.clause("controller:");
    putBits(t, err.data[1], kCrtlBits);
  }
  if ((c & can_err::kAck) != 0) t.clause("no ACK (no other node on the bus?)");
  if ((c & can_err::kTxTimeout) != 0) t.clause("TX timeout");
  if ((c & can_err::kLostArb) != 0) {
    t.clause("lost arbitration at bit ");
    t.putDecimal(err.data[0]);
  }
  if ((c & can_err::kProt) != 0) {
    t.clause("protocol violation:");
    putBits(t, err.data[2], kProtBits);
    if (err.data[3] != 0) {
      t.put(" at location ");
      t.putHexByte(err.data[3]);
    }
  }
  if ((c & can_err::kTrx) != 0) {
    t.clause("transceiver status ");
    t.putHexByte(err.data[4]);
  }
  if ((c & can_err::kBusError) != 0) t.clause("bus error");
  if ((c & can_err::kCnt) != 0) {
    t.clause("error counters TX ");
    t.putDecimal(err.data[6]);
    t.put(" RX ");
    t.putDecimal(err.data[7]);
  }
  constexpr std::uint32_t kKnown = 0x3FF;
  if ((c & ~kKnown) != 0 || c == 0) t.clause(c == 0 ? "no error class set" : "unknown error class bits");
  return t.length();
}

std::string describeErrorFrame(const CanFrame& err) {
  std::array<char, 256> buf{};
  const std::size_t n = describeErrorFrame(err, buf.data(), buf.size());
  return std::string(buf.data(), n);
}

}  // namespace rrf::hw
