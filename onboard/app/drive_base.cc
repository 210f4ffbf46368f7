#include "onboard/app/drive_base.h"

#include <array>

#include "onboard/common/status_macros.h"

namespace avs::onboard::app {

using drivers::canopen::DriveIoResult;
using drivers::canopen::RecoveryEvent;

DriveBase::DriveBase(drivers::canopen::DrivesConfig config, hal::CanBusInterface* bus, LogSink log)
    : bus_(bus), drives_(std::move(config), bus), log_(std::move(log)) {}

DriveBase::~DriveBase() { StopLog(); }

absl::Status DriveBase::Configure() {
  AVS_RETURN_IF_ERROR(drives_.Configure());
  std::optional<size_t> left = drives_.FindAxis("left"), right = drives_.FindAxis("right");
  if (!left || !right) {
    return absl::InvalidArgumentError("drives.axes: the base needs one axis named 'left' and one named 'right'");
  }
  left_ = *left;
  right_ = *right;
  return bus_->Configure();
}

absl::Status DriveBase::Activate() {
  AVS_RETURN_IF_ERROR(bus_->Activate());
  // Supervision (heartbeat and boot timeouts) starts with the first control
  // cycle, not here: the loop thread's start-up (mlockall faults in every page)
  // must not count as drive silence.
  start_pending_ = true;
  active_ = true;
  if (log_ && !logging_.exchange(true)) log_thread_ = std::thread([this] { LogLoop(); });
  return absl::OkStatus();
}

void DriveBase::Deactivate() {
  if (active_) {
    active_ = false;
    drives_.Deactivate().IgnoreError();  // best effort: a final quick stop
    bus_->Deactivate().IgnoreError();
  }
  StopLog();
}

std::string DriveBase::Describe(const RecoveryEvent& event) const {
  const size_t axis = event.axis;
  return drivers::canopen::DescribeRecoveryEvent(
      event, axis < drives_.config().axes.size() ? drives_.config().axes[axis].name : std::string("?"));
}

void DriveBase::DrainToLog() {
  RecoveryEvent e;
  while (events_.TryPop(&e)) log_(Describe(e));
}

void DriveBase::LogLoop() {
  std::unique_lock<std::mutex> lock(log_mu_);
  while (logging_.load()) {
    lock.unlock();
    DrainToLog();
    lock.lock();
    // Events are rare: look ten times a second, and at once when stopping.
    log_cv_.wait_for(lock, std::chrono::milliseconds(100), [this] { return !logging_.load(); });
  }
  lock.unlock();
  DrainToLog();  // what the last cycles produced
}

void DriveBase::StopLog() {
  {
    std::lock_guard<std::mutex> lock(log_mu_);
    if (!logging_.exchange(false)) return;
  }
  log_cv_.notify_all();
  if (log_thread_.joinable()) log_thread_.join();
}

control::IoResult DriveBase::Read(double now_s, double, control::WheelFeedback* out) noexcept {
  if (start_pending_) {
    start_pending_ = false;
    start_failed_ = !drives_.Activate(ToNs(now_s)).ok();
    drives_.Enable();
  }
  if (start_failed_) {
    out->fault = true;
    return control::IoResult::kError;
  }
  const DriveIoResult r = drives_.Read(ToNs(now_s));
  const drivers::canopen::DriveSystemStatus& s = drives_.status();
  const auto& left = drives_.axis_status(left_);
  const auto& right = drives_.axis_status(right_);
  out->left_rad = left.position_rad;
  out->right_rad = right.position_rad;
  out->left_radps = left.velocity_radps;
  out->right_radps = right.velocity_radps;
  out->enabled = s.all_enabled;
  out->fault = s.stop_latched || s.faulted_axes != 0;
  out->fault_recovering = s.recovering;
  out->heartbeat_lost = false;
  out->emcy_code = 0;
  for (size_t i = 0; i < drives_.axis_count(); ++i) {
    const auto& a = drives_.axis_status(i);
    if ((a.faults & drivers::canopen::kAxisFaultHeartbeatLost) != 0) out->heartbeat_lost = true;
    if (a.emcy_count > 0 && a.last_emcy.error_code != 0) out->emcy_code = a.last_emcy.error_code;
  }
  if (r == DriveIoResult::kBusError) return control::IoResult::kError;
  if (r == DriveIoResult::kNotActive) return control::IoResult::kNoData;
  // Odometry needs both encoders heard from at least once.
  return left.feedback_valid && right.feedback_valid ? control::IoResult::kOk : control::IoResult::kNoData;
}

control::IoResult DriveBase::Write(double now_s, double period_s, double left_radps, double right_radps,
                                   bool quick_stop) noexcept {
  std::array<double, 8> wheels{};
  if (drives_.axis_count() > wheels.size()) return control::IoResult::kError;
  if (quick_stop) {
    drives_.QuickStopAll();
  } else {
    drives_.Enable();
    wheels[left_] = left_radps;
    wheels[right_] = right_radps;
  }
  drives_.SetWheelVelocities(std::span<const double>(wheels.data(), drives_.axis_count()));
  const DriveIoResult r = drives_.Write(ToNs(now_s), ToNs(period_s));
  for (const RecoveryEvent& e : drives_.recovery_events()) {
    if (!events_.TryPush(e)) events_lost_.fetch_add(1, std::memory_order_relaxed);
  }
  return r == DriveIoResult::kOk ? control::IoResult::kOk : control::IoResult::kError;
}

}  // namespace avs::onboard::app
