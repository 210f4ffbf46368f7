// Throughput of the cannelloni codec and the in-process bus (frames per second
// are reported as items_per_second).
#include <benchmark/benchmark.h>

#include <vector>

#include "onboard/hal/can/cannelloni_codec.h"
#include "onboard/hal/can/in_process_bus.h"

namespace avs::onboard::hal {
namespace {

std::vector<CanFrame> Frames(size_t n) {
  std::vector<CanFrame> frames;
  for (size_t i = 0; i < n; ++i) {
    frames.push_back(CanFrame::Standard(0x181 + i % 8, {0x37, 0x02, 1, 2, 3, 4, 5, 6}));
  }
  return frames;
}

void BM_CannelloniEncode(benchmark::State& state) {
  const auto frames = Frames(static_cast<size_t>(state.range(0)));
  std::vector<uint8_t> out(kCannelloniHeaderSize + frames.size() * kCannelloniMaxFrameSize);
  uint8_t seq = 0;
  for (auto _ : state) {
    size_t n = 0;
    benchmark::DoNotOptimize(EncodeCannelloniPacket(seq++, frames, out, &n));
    benchmark::DoNotOptimize(n);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_CannelloniEncode)->Arg(1)->Arg(16)->Arg(100);

void BM_CannelloniDecode(benchmark::State& state) {
  const auto frames = Frames(static_cast<size_t>(state.range(0)));
  std::vector<uint8_t> packet(kCannelloniHeaderSize + frames.size() * kCannelloniMaxFrameSize);
  size_t n = 0;
  EncodeCannelloniPacket(0, frames, packet, &n);
  packet.resize(n);
  std::vector<CanFrame> out(frames.size());
  for (auto _ : state) {
    CannelloniPacketInfo info;
    benchmark::DoNotOptimize(DecodeCannelloniPacket(packet, out, &info));
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_CannelloniDecode)->Arg(1)->Arg(16)->Arg(100);

void BM_InProcessSendReceive(benchmark::State& state) {
  InProcessBus bus;
  auto tx = bus.CreateEndpoint({.name = "tx", .rx_capacity = 256});
  auto rx = bus.CreateEndpoint({.name = "rx", .rx_capacity = 256});
  (void)tx->Configure();
  (void)rx->Configure();
  (void)tx->Activate();
  (void)rx->Activate();
  const CanFrame f = CanFrame::Standard(0x201, {0x0F, 0, 1, 2, 3, 4});
  CanFrame got;
  for (auto _ : state) {
    tx->Send(f);
    benchmark::DoNotOptimize(rx->Receive(&got));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_InProcessSendReceive);

}  // namespace
}  // namespace avs::onboard::hal

BENCHMARK_MAIN();
