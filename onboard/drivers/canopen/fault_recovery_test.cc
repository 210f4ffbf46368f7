#include "onboard/drivers/canopen/fault_recovery.h"

#include <gtest/gtest.h>

#include <initializer_list>

namespace avs::onboard::drivers::canopen {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

AxisStatus Faulted(uint32_t faults, uint16_t first_emcy = 0, uint16_t non_comm_emcy = 0) {
  AxisStatus s;
  s.faults = faults;
  s.fault_emcy_code = first_emcy;
  s.fault_emcy_non_comm_code = non_comm_emcy;
  return s;
}

TEST(FaultRecoveryTest, TheTransientCommunicationCodesAreExactlyTheFour) {
  for (uint16_t code : {0x8110, 0x8120, 0x8130, 0x8140}) EXPECT_TRUE(IsTransientCommunicationEmcy(code)) << code;
  for (uint16_t code : {0x0000, 0x8100, 0x8150, 0x8200, 0x8210, 0x8611, 0x2310, 0x4310, 0x1000, 0x8131}) {
    EXPECT_FALSE(IsTransientCommunicationEmcy(code)) << std::hex << code;
  }
}

TEST(FaultRecoveryTest, HeartbeatEmcyWithTheDriveFaultIsACommunicationFault) {
  // What a drive that lost our heartbeat reports: EMCY 0x8130, then Fault
  // (0x6007 = 1) or an unexpected quick stop (0x6007 = 3).
  for (const uint32_t faults :
       std::initializer_list<uint32_t>{kAxisFaultEmcy | kAxisFaultDrive, kAxisFaultEmcy | kAxisFaultUnexpectedState,
                                       kAxisFaultEmcy, kAxisFaultDrive | kAxisFaultEmcy | kAxisFaultHeartbeatLost}) {
    const FaultDiagnosis d = DiagnoseFault(Faulted(faults, kEmcyHeartbeat));
    EXPECT_EQ(d.fault_class, FaultClass::kCommunication) << faults;
    EXPECT_EQ(d.emcy_code, kEmcyHeartbeat);
  }
  EXPECT_EQ(DiagnoseFault(Faulted(kAxisFaultEmcy, kEmcyBusOffRecovered)).fault_class, FaultClass::kCommunication);
}

TEST(FaultRecoveryTest, ASilentDriveIsACommunicationFaultWithoutEmcy) {
  const FaultDiagnosis d = DiagnoseFault(Faulted(kAxisFaultHeartbeatLost));
  EXPECT_EQ(d.fault_class, FaultClass::kCommunication);
  EXPECT_EQ(d.emcy_code, 0);
  EXPECT_EQ(d.fault_bit, static_cast<uint32_t>(kAxisFaultHeartbeatLost));
  EXPECT_EQ(DescribeFaultCause(d), "heartbeat lost");
  EXPECT_EQ(DiagnoseFault(Faulted(kAxisFaultHeartbeatLost | kAxisFaultUnexpectedState)).fault_class,
            FaultClass::kCommunication);
}

TEST(FaultRecoveryTest, EverythingElseNeedsAPerson) {
  struct Case {
    const char* what;
    AxisStatus status;
    uint16_t emcy;
    uint32_t bit;
  };
  const Case cases[] = {
      {"over-current", Faulted(kAxisFaultEmcy | kAxisFaultDrive, kEmcyOverCurrent, kEmcyOverCurrent), kEmcyOverCurrent,
       kAxisFaultEmcy},
      {"over-temperature after a heartbeat EMCY",
       Faulted(kAxisFaultEmcy | kAxisFaultDrive, kEmcyHeartbeat, kEmcyOverTemperature), kEmcyOverTemperature,
       kAxisFaultEmcy},
      {"following error", Faulted(kAxisFaultEmcy, kEmcyFollowingError, kEmcyFollowingError), kEmcyFollowingError,
       kAxisFaultEmcy},
      {"generic communication", Faulted(kAxisFaultEmcy, kEmcyCommunication, kEmcyCommunication), kEmcyCommunication,
       kAxisFaultEmcy},
      {"Fault and no EMCY", Faulted(kAxisFaultDrive), 0, kAxisFaultDrive},
      {"Fault, no EMCY, drive also silent", Faulted(kAxisFaultDrive | kAxisFaultHeartbeatLost), 0, kAxisFaultDrive},
      {"left Operation Enabled, no reason given", Faulted(kAxisFaultUnexpectedState), 0, kAxisFaultUnexpectedState},
      {"rebooted", Faulted(kAxisFaultHeartbeatLost | kAxisFaultUnexpectedBoot), 0, kAxisFaultUnexpectedBoot},
      {"rebooted, with a heartbeat EMCY", Faulted(kAxisFaultEmcy | kAxisFaultUnexpectedBoot, kEmcyHeartbeat), 0,
       kAxisFaultUnexpectedBoot},
      {"boot timeout", Faulted(kAxisFaultBootTimeout), 0, kAxisFaultBootTimeout},
      {"enable timeout", Faulted(kAxisFaultEnableTimeout), 0, kAxisFaultEnableTimeout},
  };
  for (const Case& c : cases) {
    const FaultDiagnosis d = DiagnoseFault(c.status);
    EXPECT_EQ(d.fault_class, FaultClass::kNeedsOperator) << c.what;
    EXPECT_EQ(d.emcy_code, c.emcy) << c.what;
    EXPECT_EQ(d.fault_bit, c.bit) << c.what;
  }
  EXPECT_EQ(DiagnoseFault(AxisStatus{}).fault_class, FaultClass::kNone);
}

TEST(FaultRecoveryTest, RateLimiterAllowsNInAnyWindow) {
  ResetRateLimiter limiter(3, seconds(60));
  EXPECT_EQ(limiter.max_per_window(), 3u);
  EXPECT_TRUE(limiter.TryRecord(seconds(0)));
  EXPECT_TRUE(limiter.TryRecord(seconds(10)));
  EXPECT_TRUE(limiter.TryRecord(seconds(20)));
  EXPECT_EQ(limiter.CountAt(seconds(20)), 3u);
  EXPECT_FALSE(limiter.TryRecord(seconds(30))) << "a fourth within the minute";
  EXPECT_FALSE(limiter.TryRecord(seconds(59)));
  EXPECT_EQ(limiter.CountAt(seconds(60)), 2u) << "the first has left the window";
  EXPECT_TRUE(limiter.TryRecord(seconds(60)));
  EXPECT_FALSE(limiter.TryRecord(seconds(65)));
  EXPECT_TRUE(limiter.TryRecord(seconds(70)));
  EXPECT_EQ(limiter.CountAt(seconds(70)), 3u);
  EXPECT_EQ(limiter.CountAt(seconds(200)), 0u);
  limiter.Clear();
  EXPECT_EQ(limiter.CountAt(seconds(70)), 0u);
}

TEST(FaultRecoveryTest, EventsReadAsOneLogLineEach) {
  RecoveryEvent e;
  e.kind = RecoveryEventKind::kResetIssued;
  e.diagnosis = {FaultClass::kCommunication, kEmcyHeartbeat, kAxisFaultEmcy};
  e.resets_this_minute = 1;
  e.max_resets_per_minute = 3;
  EXPECT_EQ(DescribeRecoveryEvent(e, "left"),
            "drives: fault reset after EMCY 0x8130 on axis left (1 of 3 this minute)");
  e.diagnosis = {FaultClass::kCommunication, 0, kAxisFaultHeartbeatLost};
  e.resets_this_minute = 2;
  EXPECT_EQ(DescribeRecoveryEvent(e, "right"),
            "drives: fault reset after heartbeat lost on axis right (2 of 3 this minute)");

  e.kind = RecoveryEventKind::kNeedsOperator;
  e.diagnosis = {FaultClass::kNeedsOperator, kEmcyOverCurrent, kAxisFaultEmcy};
  EXPECT_EQ(DescribeRecoveryEvent(e, "left"),
            "drives: axis left: EMCY 0x2310 (current) is not a communication fault: latched, a person must check "
            "the drive and reset it");
  e.diagnosis = {FaultClass::kNeedsOperator, 0, kAxisFaultDrive};
  EXPECT_EQ(DescribeRecoveryEvent(e, "left"),
            "drives: axis left: drive fault with no communication EMCY to explain it is not a communication fault: "
            "latched, a person must check the drive and reset it");

  e.kind = RecoveryEventKind::kRateLimited;
  e.diagnosis = {FaultClass::kCommunication, kEmcyHeartbeat, kAxisFaultEmcy};
  e.resets_this_minute = 3;
  EXPECT_EQ(DescribeRecoveryEvent(e, "left"),
            "drives: axis left: EMCY 0x8130 not reset: 3 automatic resets in the last minute already "
            "(drives.max_fault_resets_per_min: 3); latched until the minute has passed or an explicit reset");
  e.kind = RecoveryEventKind::kAutoResetOff;
  EXPECT_EQ(DescribeRecoveryEvent(e, "left"),
            "drives: axis left: EMCY 0x8130 not reset (drives.auto_reset_comm_faults: false); latched until an "
            "explicit reset");
  for (RecoveryEventKind k : {RecoveryEventKind::kResetDone, RecoveryEventKind::kResetFailed}) {
    e.kind = k;
    const std::string line = DescribeRecoveryEvent(e, "left");
    EXPECT_EQ(line.rfind("drives: ", 0), 0u) << line;
    EXPECT_NE(line.find("axis left"), std::string::npos) << line;
    EXPECT_NE(line.find("EMCY 0x8130"), std::string::npos) << line;
  }
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
