// Recording throughput: MCAP writing of typical telemetry (a 667-ray laser scan,
// odometry), straight through McapWriter and end to end through the Recorder
// (serialization on the caller, queue, writer thread, file). Files go to $TMPDIR.
#include <benchmark/benchmark.h>

#include <string>

#include "onboard/recorder/mcap/mcap_writer.h"
#include "onboard/recorder/mcap/protobuf_schema.h"
#include "onboard/recorder/mcap/test_messages.h"
#include "onboard/recorder/recorder.h"

namespace avs::onboard::recorder {
namespace {

using testing::MakeOdometry;
using testing::MakeScan;
using testing::ScopedTempDir;

constexpr uint64_t kT0 = 1'700'000'000'000'000'000ull;

// McapWriter alone; state.range(0): 0 = laser scans, 1 = odometry. Files rotate
// every 64 MiB so the benchmark's disk use stays bounded.
void BM_McapWriter(benchmark::State& state) {
  ScopedTempDir dir;
  const v1::Telemetry message = state.range(0) == 0 ? MakeScan(1, kT0) : MakeOdometry(1, kT0);
  const std::string data = message.SerializeAsString();
  std::unique_ptr<mcap::McapWriter> writer;
  uint16_t channel = 0;
  int file = 0;
  auto open = [&] {
    mcap::McapWriterOptions o;
    o.sync = false;
    writer = *mcap::McapWriter::Create(dir.File("bench-" + std::to_string(file++) + ".mcap"), o);
    const uint16_t schema =
        *writer->AddSchema("avs.v1.Telemetry", "protobuf", mcap::FileDescriptorSetFor(v1::Telemetry::descriptor()));
    channel = *writer->AddChannel("/telemetry", "protobuf", schema);
  };
  open();
  uint64_t t = kT0;
  uint32_t seq = 0;
  for (auto _ : state) {
    if (!writer->WriteMessage(channel, seq++, t, t, data).ok()) state.SkipWithError("write failed");
    t += 1000;
    if (writer->data_bytes() > (uint64_t{64} << 20)) {
      state.PauseTiming();
      (void)writer->Close();
      std::filesystem::remove(writer->path());
      open();
      state.ResumeTiming();
    }
  }
  (void)writer->Close();
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(data.size()));
  state.SetLabel(state.range(0) == 0 ? "laser scan 667 floats" : "odometry");
  state.counters["payload_B"] = static_cast<double>(data.size());
  // Named figures (for tools/bench/figures.json): messages/s and payload MB/s.
  const std::string kind = state.range(0) == 0 ? "scan" : "odom";
  const double n = static_cast<double>(state.iterations());
  state.counters["mcap_write_" + kind + "_msgs_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["mcap_write_" + kind + "_MBps"] =
      benchmark::Counter(n * static_cast<double>(data.size()) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_McapWriter)->Arg(0)->Arg(1);

// The Recorder end to end: each iteration records one scan and nine odometry
// messages (a 10 Hz laser with 90 Hz odometry), from protobuf message to file;
// the time includes draining the queue and closing the files.
void BM_RecorderEndToEnd(benchmark::State& state) {
  ScopedTempDir dir;
  const v1::Telemetry scan = MakeScan(1, kT0);
  const v1::Telemetry odom = MakeOdometry(1, kT0);
  const int64_t bytes_per_iteration = static_cast<int64_t>(scan.ByteSizeLong() + 9 * odom.ByteSizeLong());
  int64_t dropped = 0;
  for (auto _ : state) {
    state.PauseTiming();
    RecorderOptions o;
    o.directory = dir.File("rec");
    o.sync = false;
    auto recorder = *Recorder::Create(o);
    recorder->Start();
    state.ResumeTiming();
    uint64_t t = kT0;
    for (int i = 0; i < 1000; ++i) {
      recorder->Record(kTelemetryTopic, scan, t);
      for (int k = 0; k < 9; ++k) recorder->Record(kTelemetryTopic, odom, t + static_cast<uint64_t>(k));
      t += 100'000'000;
    }
    (void)recorder->Close();
    state.PauseTiming();
    dropped += static_cast<int64_t>(recorder->stats().dropped_queue_full);
    for (const std::string& f : recorder->files()) std::filesystem::remove(f);
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * 10000);
  state.SetBytesProcessed(state.iterations() * 1000 * bytes_per_iteration);
  state.counters["dropped"] = static_cast<double>(dropped);
  const double n = static_cast<double>(state.iterations());
  state.counters["recorder_msgs_per_s"] = benchmark::Counter(n * 10000, benchmark::Counter::kIsRate);
  state.counters["recorder_MBps"] =
      benchmark::Counter(n * 1000 * static_cast<double>(bytes_per_iteration) / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RecorderEndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime();

// What Record() costs the calling thread (serialize + enqueue), one laser scan.
// A fixed 10000 scans (29 MB) fit the default queue, so none takes the drop path
// however far the writer thread lags.
void BM_RecordCallerCost(benchmark::State& state) {
  ScopedTempDir dir;
  RecorderOptions o;
  o.directory = dir.File("rec");
  o.sync = false;
  o.max_bytes = uint64_t{64} << 20;
  auto recorder = *Recorder::Create(o);
  recorder->Start();
  const v1::Telemetry scan = MakeScan(1, kT0);
  uint64_t t = kT0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(recorder->Record(kTelemetryTopic, scan, t));
    t += 1000;
  }
  (void)recorder->Close();
  state.SetItemsProcessed(state.iterations());
  state.counters["dropped"] = static_cast<double>(recorder->stats().dropped_queue_full);
}
BENCHMARK(BM_RecordCallerCost)->Iterations(10000)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace avs::onboard::recorder

BENCHMARK_MAIN();
