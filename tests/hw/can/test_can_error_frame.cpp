// Error-frame decoding into bus state and text (shared by the SocketCAN backend and the virtual hub).
#include <gtest/gtest.h>

#include <array>

#include "can/can_error_frame.hpp"

namespace rrf::hw {
namespace {

TEST(CanErrorFrame, MakeErrorFrameLooksLikeTheKernels) {
  const CanFrame f = makeErrorFrame(can_err::kCrtl, can_err::kCrtlTxPassive);
  EXPECT_TRUE(f.isError());
  EXPECT_EQ(f.id, 0x004u);
  EXPECT_EQ(f.len, 8);
  EXPECT_EQ(f.data[1], 0x20);
}

TEST(CanErrorFrame, StateTransitions) {
  EXPECT_EQ(busStateAfter(BusState::Active, makeErrorFrame(can_err::kBusOff)), BusState::BusOff);
  EXPECT_EQ(busStateAfter(BusState::BusOff, makeErrorFrame(can_err::kRestarted)), BusState::Active);
  EXPECT_EQ(busStateAfter(BusState::Active, makeErrorFrame(can_err::kCrtl, can_err::kCrtlRxWarning)),
            BusState::Warning);
  EXPECT_EQ(busStateAfter(BusState::Warning, makeErrorFrame(can_err::kCrtl, can_err::kCrtlTxPassive)),
            BusState::Passive);
  // Passive wins over warning in one frame.
  EXPECT_EQ(busStateAfter(BusState::Active,
                          makeErrorFrame(can_err::kCrtl, can_err::kCrtlTxWarning | can_err::kCrtlRxPassive)),
            BusState::Passive);
  EXPECT_EQ(busStateAfter(BusState::Passive, makeErrorFrame(can_err::kCrtl, can_err::kCrtlActive)), BusState::Active);
  // No ACK, protocol errors and overflows say nothing about the state.
  EXPECT_EQ(busStateAfter(BusState::Warning, makeErrorFrame(can_err::kAck)), BusState::Warning);
  EXPECT_EQ(busStateAfter(BusState::Passive, makeErrorFrame(can_err::kProt, 0, can_err::kProtStuff)),
            BusState::Passive);
  EXPECT_EQ(busStateAfter(BusState::Active, makeErrorFrame(can_err::kCrtl, can_err::kCrtlRxOverflow)),
            BusState::Active);
  // A data frame is not an error frame.
  CanFrame data;
  data.id = can_err::kBusOff;
  EXPECT_EQ(busStateAfter(BusState::Active, data), BusState::Active);
}

TEST(CanErrorFrame, DescribesEveryClassInWords) {
  EXPECT_EQ(describeErrorFrame(makeErrorFrame(can_err::kBusOff)), "bus-off");
  EXPECT_EQ(describeErrorFrame(makeErrorFrame(can_err::kRestarted)), "controller restarted");
  EXPECT_EQ(describeErrorFrame(makeErrorFrame(can_err::kCrtl, can_err::kCrtlTxPassive | can_err::kCrtlRxPassive)),
            "controller: RX passive, TX passive");
  EXPECT_EQ(describeErrorFrame(makeErrorFrame(can_err::kAck | can_err::kCrtl, can_err::kCrtlTxWarning)),
            "controller: TX warning; no ACK (no other node on the bus?)");
  CanFrame prot = makeErrorFrame(can_err::kProt | can_err::kBusError, 0, can_err::kProtStuff | can_err::kProtTx);
  prot.data[3] = 0x0A;
  EXPECT_EQ(describeErrorFrame(prot),
            "protocol violation: bit stuffing error, on transmission at location 0x0A; bus error");
  CanFrame cnt = makeErrorFrame(can_err::kCnt | can_err::kLostArb);
  cnt.data[0] = 12;
  cnt.data[6] = 130;
  cnt.data[7] = 7;
  EXPECT_EQ(describeErrorFrame(cnt), "lost arbitration at bit 12; error counters TX 130 RX 7");
  CanFrame trx = makeErrorFrame(can_err::kTrx | can_err::kTxTimeout);
  trx.data[4] = 0x04;
  EXPECT_EQ(describeErrorFrame(trx), "TX timeout; transceiver status 0x04");
  EXPECT_EQ(describeErrorFrame(makeErrorFrame(can_err::kCrtl)), "controller: unspecified");
  EXPECT_EQ(describeErrorFrame(makeErrorFrame(0)), "no error class set");
  EXPECT_EQ(describeErrorFrame(makeErrorFrame(0x1000)), "unknown error class bits");
  EXPECT_EQ(describeErrorFrame(CanFrame{}), "not an error frame");
}

TEST(CanErrorFrame, FixedBufferTruncatesSafely) {
  std::array<char, 8> buf{};
  buf.fill('x');
  const std::size_t n = describeErrorFrame(makeErrorFrame(can_err::kBusOff | can_err::kAck), buf.data(), buf.size());
  EXPECT_EQ(n, 7u);
  EXPECT_EQ(std::string(buf.data()), "bus-off");
  EXPECT_EQ(describeErrorFrame(makeErrorFrame(can_err::kBusOff), buf.data(), 0), 0u);
}

}  // namespace
}  // namespace rrf::hw
