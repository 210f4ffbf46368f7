// Proves the RT paths of the CAN stack never touch the heap (STYLE.md: "Prove
// it with a test that fails on any heap allocation inside the loop"): global
// operator new is replaced and counts calls while a guard is active.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "onboard/drivers/canopen/drive_system.h"
#include "onboard/hal/can/cannelloni_codec.h"
#include "onboard/hal/can/fake_can_bus.h"
#include "onboard/hal/can/in_process_bus.h"
#include "onboard/hal/can/udp_can_bus.h"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<int> g_allocations{0};

void* Allocate(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return Allocate(n); }
void* operator new[](std::size_t n) { return Allocate(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace avs::onboard::drivers::canopen {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

// Counts allocations between construction and count().
class AllocationCounter {
 public:
  AllocationCounter() {
    g_allocations.store(0);
    g_counting.store(true);
  }
  ~AllocationCounter() { g_counting.store(false); }
  int count() {
    g_counting.store(false);
    return g_allocations.load();
  }
};

TEST(CanStackNoAllocTest, CounterWorks) {
  AllocationCounter c;
  auto* p = new int(3);
  delete p;
  EXPECT_EQ(c.count(), 1);
}

TEST(CanStackNoAllocTest, DriveSystemCycle) {
  DrivesConfig config;
  config.axes.push_back({"left", 1, 4096, 24.0, false, 10.0, DefaultPdoLayout(1)});
  config.axes.push_back({"right", 2, 4096, 24.0, true, 10.0, DefaultPdoLayout(2)});
  hal::FakeCanBus bus(256);
  ASSERT_TRUE(bus.Configure().ok());
  ASSERT_TRUE(bus.Activate().ok());
  DriveSystem system(config, &bus);
  ASSERT_TRUE(system.Configure().ok());
  nanoseconds now{0};
  ASSERT_TRUE(system.Activate(now).ok());
  system.Enable();
  const Cia402State sequence[] = {Cia402State::kSwitchOnDisabled, Cia402State::kReadyToSwitchOn,
                                  Cia402State::kSwitchedOn, Cia402State::kOperationEnabled};
  int allocations = 0;
  for (int cycle = 0; cycle < 400; ++cycle) {
    // The scripted drives' frames are prepared outside the measured region.
    bus.ClearSent();
    const Cia402State s = sequence[cycle < 3 ? cycle : 3];
    for (uint8_t node : {1, 2}) {
      if (cycle % 10 == 0) bus.Inject(MakeHeartbeat(node, NmtState::kOperational));
      bus.Inject(PackTpdo(DefaultPdoLayout(node).tpdos[0], {StatuswordFor(s), 1000 * cycle, 0}));
      bus.Inject(PackTpdo(DefaultPdoLayout(node).tpdos[1], {0, 0, 17 * cycle}));
    }
    if (cycle == 200) bus.Inject(MakeEmcy(2, {kEmcyOverCurrent, 0x03, {}}));
    if (cycle == 250) system.RequestFaultReset();
    // A heartbeat EMCY: reset by the system itself after the hold time.
    if (cycle == 340) bus.Inject(MakeEmcy(1, {kEmcyHeartbeat, 0x11, {}}));
    now += milliseconds(10);
    const double w[] = {0.5, -0.5};
    AllocationCounter counter;
    system.Read(now);
    system.SetWheelVelocities(w);
    if (cycle == 300) system.QuickStopAll();
    if (cycle == 320) system.Enable();
    system.Write(now, milliseconds(10));
    allocations += counter.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(system.status().frames_received, 0u);
  EXPECT_EQ(system.status().stop_events, 2u) << "the EMCY paths ran";
  EXPECT_EQ(system.status().auto_fault_resets, 1u) << "the automatic reset ran";
  EXPECT_EQ(system.status().faults_left_latched, 1u) << "the over-current was left for a person";
  EXPECT_FALSE(system.status().stop_latched);
}

TEST(CanStackNoAllocTest, InProcessBusSendReceive) {
  hal::InProcessBus bus;
  auto a = bus.CreateEndpoint({.name = "a", .rx_capacity = 64});
  auto b = bus.CreateEndpoint({.name = "b", .rx_capacity = 64});
  ASSERT_TRUE(a->Configure().ok() && b->Configure().ok() && a->Activate().ok() && b->Activate().ok());
  hal::CanFrame f = hal::CanFrame::Standard(0x201, {0x0F, 0, 1, 2, 3, 4});
  AllocationCounter counter;
  for (int i = 0; i < 1000; ++i) {
    a->Send(f);
    b->Receive(&f);
    (void)b->counters();
  }
  EXPECT_EQ(counter.count(), 0);
}

TEST(CanStackNoAllocTest, UdpBusAndCodec) {
  uint16_t a_port = 0;
  {  // a port that was free a moment ago, for `a`
    hal::UdpCanOptions o;
    o.remote_port = 9;
    hal::UdpCanBus probe(o);
    ASSERT_TRUE(probe.Configure().ok());
    a_port = probe.local_port();
  }
  hal::UdpCanOptions ob;
  ob.remote_port = a_port;
  hal::UdpCanBus b(ob);
  ASSERT_TRUE(b.Configure().ok());
  hal::UdpCanOptions oa;
  oa.local_port = a_port;
  oa.remote_port = b.local_port();
  hal::UdpCanBus a(oa);
  ASSERT_TRUE(a.Configure().ok());
  ASSERT_TRUE(a.Activate().ok() && b.Activate().ok());
  hal::CanFrame f = hal::CanFrame::Standard(0x181, {0x37, 0x06, 1, 2, 3, 4});
  uint8_t packet[64];
  hal::CanFrame decoded[4];
  int received = 0;
  AllocationCounter counter;
  for (int i = 0; i < 200; ++i) {
    a.Send(f);
    hal::CanFrame got;
    b.WaitReadable(milliseconds(100));  // poll(2): blocking, but allocation-free
    if (b.Receive(&got) == hal::CanReceiveResult::kFrame) ++received;
    size_t n = 0;
    hal::EncodeCannelloniPacket(0, std::span<const hal::CanFrame>(&f, 1), packet, &n);
    hal::CannelloniPacketInfo info;
    hal::DecodeCannelloniPacket(std::span<const uint8_t>(packet, n), decoded, &info);
  }
  const int allocations = counter.count();
  EXPECT_EQ(allocations, 0);
  EXPECT_GT(received, 0);
}

}  // namespace
}  // namespace avs::onboard::drivers::canopen
