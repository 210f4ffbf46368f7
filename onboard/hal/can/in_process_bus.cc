#include "onboard/hal/can/in_process_bus.h"

#include <atomic>
#include <mutex>
#include <vector>

#include "absl/strings/str_cat.h"
#include "onboard/hal/can/can_counters.h"
#include "onboard/hal/can/can_error.h"
#include "onboard/hal/can/spsc_ring.h"

namespace avs::onboard::hal {
namespace internal {

struct InProcessMessage {
  uint64_t sequence;
  CanFrame frame;
};

// Bus-owned state of one endpoint; lives as long as the bus core.
struct InProcessSlot {
  std::atomic<bool> active{false};
  // inbound[i]: frames sent by slot i to this slot. Written once before the
  // slot is published through InProcessBusCore::configured.
  std::vector<std::unique_ptr<SpscRing<InProcessMessage>>> inbound;
  AtomicCanCounters counters;  // rx_dropped is incremented by senders
};

struct InProcessBusCore {
  explicit InProcessBusCore(size_t max_endpoints) {
    slots.reserve(max_endpoints);
    for (size_t i = 0; i < max_endpoints; ++i) slots.push_back(std::make_unique<InProcessSlot>());
  }
  std::mutex attach_mu;  // Configure() only; never taken by Send/Receive
  std::vector<std::unique_ptr<InProcessSlot>> slots;
  std::atomic<size_t> configured{0};  // slots [0, configured) are attached
  std::atomic<uint64_t> sequence{0};
  std::atomic<CanBusState> injected{CanBusState::kErrorActive};
};

}  // namespace internal

namespace {

using internal::InProcessBusCore;
using internal::InProcessMessage;
using internal::InProcessSlot;

class InProcessEndpoint final : public CanBusInterface {
 public:
  InProcessEndpoint(std::shared_ptr<InProcessBusCore> core, InProcessEndpointOptions options)
      : core_(std::move(core)), options_(std::move(options)) {}

  ~InProcessEndpoint() override {
    if (slot_ != nullptr) slot_->active.store(false, std::memory_order_release);
  }

  absl::Status Configure() override {
    if (slot_ != nullptr) return absl::FailedPreconditionError(absl::StrCat(options_.name, ": already configured"));
    if (options_.rx_capacity == 0) {
      return absl::InvalidArgumentError(absl::StrCat(options_.name, ": rx_capacity must be positive"));
    }
    std::lock_guard<std::mutex> lock(core_->attach_mu);
    const size_t index = core_->configured.load(std::memory_order_relaxed);
    if (index >= core_->slots.size()) {
      return absl::ResourceExhaustedError(
          absl::StrCat(options_.name, ": in-process bus has no free endpoint (max ", core_->slots.size(), ")"));
    }
    InProcessSlot* slot = core_->slots[index].get();
    slot->inbound.reserve(core_->slots.size());
    for (size_t i = 0; i < core_->slots.size(); ++i) {
      slot->inbound.push_back(std::make_unique<SpscRing<InProcessMessage>>(options_.rx_capacity));
    }
    index_ = index;
    slot_ = slot;
    core_->configured.store(index + 1, std::memory_order_release);
    return absl::OkStatus();
  }

  absl::Status Activate() override {
    if (slot_ == nullptr)
      return absl::FailedPreconditionError(absl::StrCat(options_.name, ": Activate() before Configure()"));
    // Frames left from an earlier activation are stale.
    for (auto& ring : slot_->inbound) {
      while (ring->Peek() != nullptr) ring->Pop();
    }
    tracker_.Reset();
    rx_state_.store(CanBusState::kErrorActive, std::memory_order_relaxed);
    slot_->active.store(true, std::memory_order_release);
    return absl::OkStatus();
  }

  absl::Status Deactivate() override {
    if (slot_ != nullptr) slot_->active.store(false, std::memory_order_release);
    return absl::OkStatus();
  }

  CanSendResult Send(const CanFrame& frame) noexcept override {
    if (slot_ == nullptr || !slot_->active.load(std::memory_order_relaxed)) return CanSendResult::kNotActive;
    if (!frame.IsValid()) return CanSendResult::kInvalidFrame;
    if (core_->injected.load(std::memory_order_relaxed) == CanBusState::kBusOff) {
      slot_->counters.AddTxDropped();
      return CanSendResult::kBusOff;
    }
    const InProcessMessage msg{core_->sequence.fetch_add(1, std::memory_order_relaxed), frame};
    const size_t n = core_->configured.load(std::memory_order_acquire);
    for (size_t j = 0; j < n; ++j) {
      if (j == index_) continue;
      InProcessSlot* peer = core_->slots[j].get();
      if (!peer->active.load(std::memory_order_acquire)) continue;
      if (!peer->inbound[index_]->TryPush(msg)) peer->counters.AddRxDropped();
    }
    slot_->counters.AddTx();
    return CanSendResult::kOk;
  }

  CanReceiveResult Receive(CanFrame* frame) noexcept override {
    if (slot_ == nullptr || !slot_->active.load(std::memory_order_relaxed)) return CanReceiveResult::kNotActive;
    const size_t n = core_->configured.load(std::memory_order_acquire);
    // Error frames are consumed here; bound the work per call.
    for (int budget = 64; budget > 0; --budget) {
      SpscRing<InProcessMessage>* best = nullptr;
      uint64_t best_seq = 0;
      for (size_t i = 0; i < n; ++i) {
        if (i == index_) continue;
        SpscRing<InProcessMessage>* ring = slot_->inbound[i].get();
        const InProcessMessage* head = ring->Peek();
        if (head != nullptr && (best == nullptr || head->sequence < best_seq)) {
          best = ring;
          best_seq = head->sequence;
        }
      }
      if (best == nullptr) return CanReceiveResult::kEmpty;
      const CanFrame f = best->Peek()->frame;
      best->Pop();
      if (f.error()) {
        HandleErrorFrame(f);
        continue;
      }
      *frame = f;
      slot_->counters.AddRx();
      return CanReceiveResult::kFrame;
    }
    return CanReceiveResult::kEmpty;
  }

  CanBusState state() const noexcept override {
    if (slot_ == nullptr || !slot_->active.load(std::memory_order_relaxed)) return CanBusState::kStopped;
    const CanBusState injected = core_->injected.load(std::memory_order_relaxed);
    if (injected != CanBusState::kErrorActive) return injected;
    return rx_state_.load(std::memory_order_relaxed);
  }

  CanBusCounters counters() const noexcept override {
    return slot_ == nullptr ? CanBusCounters{} : slot_->counters.Snapshot();
  }

  const std::string& name() const noexcept override { return options_.name; }

 private:
  void HandleErrorFrame(const CanFrame& f) noexcept {
    slot_->counters.AddError();
    CanErrorInfo info;
    if (!DecodeCanErrorFrame(f, &info)) return;
    const CanBusState before = tracker_.state();
    const CanBusState after = tracker_.Apply(info);
    if (after == CanBusState::kBusOff && before != CanBusState::kBusOff) slot_->counters.AddBusOff();
    rx_state_.store(after, std::memory_order_relaxed);
  }

  std::shared_ptr<InProcessBusCore> core_;
  InProcessEndpointOptions options_;
  InProcessSlot* slot_ = nullptr;
  size_t index_ = 0;
  CanErrorStateTracker tracker_;
  std::atomic<CanBusState> rx_state_{CanBusState::kErrorActive};
};

}  // namespace

InProcessBus::InProcessBus(InProcessBusOptions options)
    : core_(std::make_shared<InProcessBusCore>(options.max_endpoints)) {}

InProcessBus::~InProcessBus() = default;

std::unique_ptr<CanBusInterface> InProcessBus::CreateEndpoint(InProcessEndpointOptions options) {
  return std::make_unique<InProcessEndpoint>(core_, std::move(options));
}

void InProcessBus::InjectState(CanBusState state) noexcept { core_->injected.store(state, std::memory_order_relaxed); }

}  // namespace avs::onboard::hal
