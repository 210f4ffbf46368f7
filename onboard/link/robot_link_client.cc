#include "onboard/link/robot_link_client.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <optional>
#include <cstdio>
#include <functional>
#include <random>

#include "grpcpp/create_channel.h"
#include "grpcpp/security/credentials.h"
#include "onboard/common/proto_checks.h"
#include "onboard/control/stop_reason.h"

namespace avs::onboard::link {
namespace {

using control::CommandKind;
using control::ControlLoop;

double RealtimeNow() { return control::LoopClock::RealtimeNow(); }

double ToSeconds(const google::protobuf::Timestamp& t) { return t.seconds() + t.nanos() * 1e-9; }

}  // namespace

control::Pose2 MapToOdom(const control::Pose2& odom_in_map, double x, double y, double yaw) {
  const double dx = x - odom_in_map.x, dy = y - odom_in_map.y;
  const double c = std::cos(odom_in_map.yaw), s = std::sin(odom_in_map.yaw);
  return {c * dx + s * dy, -s * dx + c * dy, std::remainder(yaw - odom_in_map.yaw, 2 * M_PI)};
}

avs::v1::CommandOutcome ToProto(control::CommandOutcome o) {
  switch (o) {
    case control::CommandOutcome::kSucceeded: return avs::v1::COMMAND_OUTCOME_SUCCEEDED;
    case control::CommandOutcome::kPreempted: return avs::v1::COMMAND_OUTCOME_PREEMPTED;
    case control::CommandOutcome::kBlocked: return avs::v1::COMMAND_OUTCOME_BLOCKED;
    case control::CommandOutcome::kAbortedSafety: return avs::v1::COMMAND_OUTCOME_ABORTED_SAFETY;
    case control::CommandOutcome::kTimedOut: return avs::v1::COMMAND_OUTCOME_TIMED_OUT;
    case control::CommandOutcome::kFailed: return avs::v1::COMMAND_OUTCOME_FAILED;
  }
  return avs::v1::COMMAND_OUTCOME_UNSPECIFIED;
}

void CommandDoneToProto(const control::CommandDone& done, avs::v1::CommandResult* result) {
  result->set_command_id(done.id);
  result->set_outcome(ToProto(done.outcome));
  result->mutable_final_pose_odom()->set_x(done.pose_odom.x);
  result->mutable_final_pose_odom()->set_y(done.pose_odom.y);
  result->mutable_final_pose_odom()->set_yaw(done.pose_odom.yaw);
  result->set_message(control::DescribeStop(done.reason));
}

RobotLinkClient::RobotLinkClient(LinkConfig config, avs::v1::Hello hello, LinkCapabilities capabilities,
                                 control::LinkHealth* health, common::SpscQueue<control::ControlCommand>* to_loop,
                                 common::SpscQueue<control::CommandDone>* from_loop,
                                 common::SpscQueue<control::StatusSample>* status)
    : config_(std::move(config)),
      hello_(std::move(hello)),
      capabilities_(capabilities),
      health_(health),
      to_loop_(to_loop),
      from_loop_(from_loop),
      status_(status) {}

RobotLinkClient::~RobotLinkClient() { Stop(); }

void RobotLinkClient::Start() {
  running_ = true;
  thread_ = std::thread([this] { Run(); });
}

void RobotLinkClient::Stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

std::string RobotLinkClient::session_id() const {
  std::lock_guard<std::mutex> lock(mu_);
  return session_id_;
}

google::protobuf::Timestamp RobotLinkClient::RobotStamp(double loop_s) const {
  const double t = clock_->RobotTime(loop_s);
  google::protobuf::Timestamp stamp;
  stamp.set_seconds(static_cast<int64_t>(std::floor(t)));
  stamp.set_nanos(static_cast<int32_t>((t - std::floor(t)) * 1e9));
  return stamp;
}

void RobotLinkClient::Record(std::string_view topic, const google::protobuf::Message& message) {
  if (recorder_ != nullptr) recorder_->Record(topic, message, static_cast<uint64_t>(RealtimeNow() * 1e9));
}

void RobotLinkClient::Publish(avs::v1::Telemetry telemetry) {
  std::lock_guard<std::mutex> lock(mu_);
  telemetry.set_sequence(next_sequence_++);
  // Recorded whether or not the link is up: nothing the robot sees is lost.
  Record(recorder::kTelemetryTopic, telemetry);
  telemetry_.push_back(std::move(telemetry));
  while (telemetry_.size() > config_.telemetry_buffer) {
    telemetry_.pop_front();
    stats_.telemetry_dropped++;
  }
}

void RobotLinkClient::DrainLoop() {
  control::StatusSample sample;
  while (status_->TryPop(&sample)) {
    if (sample.stamp_s - last_telemetry_s_ >= 1.0 / config_.telemetry_rate_hz - 1e-3) {
      last_telemetry_s_ = sample.stamp_s;
      avs::v1::Telemetry t;
      auto* odom = t.mutable_odometry();
      *odom->mutable_header()->mutable_stamp() = RobotStamp(sample.stamp_s);
      odom->mutable_header()->set_frame_id("odom");
      odom->mutable_pose()->set_x(sample.pose_odom.x);
      odom->mutable_pose()->set_y(sample.pose_odom.y);
      odom->mutable_pose()->set_yaw(sample.pose_odom.yaw);
      odom->set_linear_velocity_mps(sample.linear_mps);
      odom->set_angular_velocity_radps(sample.angular_radps);
      odom->set_distance_m(sample.distance_m);
      Publish(std::move(t));
    }
    if (sample.stamp_s - last_safety_s_ >= 0.5) {
      last_safety_s_ = sample.stamp_s;
      avs::v1::Telemetry t;
      auto* safety = t.mutable_safety_state();
      *safety->mutable_header()->mutable_stamp() = RobotStamp(sample.stamp_s);
      safety->set_link_timeout(sample.link_timeout);
      safety->set_laser_stale(sample.laser_stale);
      safety->set_drive_heartbeat_lost(sample.drive_heartbeat_lost);
      safety->set_obstacle_stop(sample.obstacle_stop);
      safety->set_stale_commands(stats_.commands_stale.load());
      safety->set_rejected_commands(stats_.commands_rejected.load());
      safety->set_closest_obstacle_m(std::isfinite(sample.closest_obstacle_m) ? sample.closest_obstacle_m : 1e9f);
      Publish(std::move(t));
    }
  }
  control::CommandDone done;
  while (from_loop_->TryPop(&done)) {
    avs::v1::ConnectRequest m;
    auto* result = m.mutable_command_result();
    *result->mutable_header()->mutable_stamp() = RobotStamp(done.stamp_s);
    CommandDoneToProto(done, result);
    if (view_results_ != nullptr) {
      std::optional<ViewOutcome> view = view_results_->Take(done.id);
      if (view && done.outcome == control::CommandOutcome::kSucceeded) {
        for (avs::v1::Detection& d : view->detections) *result->add_detections() = std::move(d);
      }
      // The perception's own words are more specific than the loop's.
      if (view && done.outcome == control::CommandOutcome::kFailed && !view->error.empty()) {
        result->set_message(view->error);
      }
    }
    if (!result->message().empty()) {
      std::string outcome = avs::v1::CommandOutcome_Name(result->outcome());
      if (outcome.rfind("COMMAND_OUTCOME_", 0) == 0) outcome.erase(0, 16);
      std::fprintf(stderr, "avs-onboard: command %llu %s: %s\n", static_cast<unsigned long long>(done.id),
                   outcome.c_str(), result->message().c_str());
    }
    Record(recorder::kResultTopic, *result);
    unsent_results_.push_back(std::move(m));
  }
}

avs::v1::AckStatus RobotLinkClient::Validate(const avs::v1::Command& command, control::ControlCommand* c) {
  if (command.id() == 0 || command.action_case() == avs::v1::Command::ACTION_NOT_SET ||
      !common::AllFinite(command)) {
    return avs::v1::ACK_STATUS_REJECTED_INVALID;
  }
  if (seen_command_ids_.count(command.id()) > 0) return avs::v1::ACK_STATUS_REJECTED_DUPLICATE;
  // On the robot clock, then in wall seconds (the server stamps with the robot's
  // last reading plus its own wall time since).
  const double age =
      clock_->WallSeconds(clock_->RobotTime(clock_->Now()) - ToSeconds(command.header().stamp()));
  if (age > config_.command_max_age_s || age < -config_.command_max_age_s) {
    return avs::v1::ACK_STATUS_REJECTED_STALE;
  }
  *c = control::ControlCommand{};
  c->id = command.id();
  if (!capabilities_.base &&
      (command.action_case() == avs::v1::Command::kStop || command.action_case() == avs::v1::Command::kFollowPath ||
       command.action_case() == avs::v1::Command::kProcessView)) {
    return avs::v1::ACK_STATUS_REJECTED_UNSUPPORTED;
  }
  switch (command.action_case()) {
    case avs::v1::Command::kStop:
      c->kind = CommandKind::kStop;
      break;
    case avs::v1::Command::kFollowPath: {
      const avs::v1::FollowPath& path = command.follow_path();
      if (path.waypoints_size() == 0 || path.waypoints_size() > control::ControlCommand::kMaxWaypoints ||
          path.max_speed_mps() < 0 || path.goal_tolerance_m() < 0) {
        return avs::v1::ACK_STATUS_REJECTED_INVALID;
      }
      control::Pose2 odom_in_map = map_to_odom_;
      if (path.has_map_to_odom()) {
        odom_in_map = {path.map_to_odom().pose().x(), path.map_to_odom().pose().y(), path.map_to_odom().pose().yaw()};
      }
      c->kind = CommandKind::kFollowPath;
      c->waypoint_count = path.waypoints_size();
      for (int i = 0; i < path.waypoints_size(); ++i) {
        const auto& w = path.waypoints(i);
        c->waypoints_odom[i] = MapToOdom(odom_in_map, w.x(), w.y(), w.yaw());
      }
      c->max_speed_mps = path.max_speed_mps();
      c->goal_tolerance_m = path.goal_tolerance_m();
      c->align_yaw = path.align_yaw();
      break;
    }
    case avs::v1::Command::kSetPanTilt:
      if (!capabilities_.pan_tilt) return avs::v1::ACK_STATUS_REJECTED_UNSUPPORTED;
      if (!PanTiltWithinLimits(command.set_pan_tilt().pan_rad(), command.set_pan_tilt().tilt_rad())) {
        return avs::v1::ACK_STATUS_REJECTED_INVALID;
      }
      c->kind = CommandKind::kSetPanTilt;
      c->pan_rad = command.set_pan_tilt().pan_rad();
      c->tilt_rad = command.set_pan_tilt().tilt_rad();
      break;
    case avs::v1::Command::kProcessView:
      return ConvertProcessView(command.process_view(), c);
    default:
      return avs::v1::ACK_STATUS_REJECTED_INVALID;
  }
  return avs::v1::ACK_STATUS_ACCEPTED;
}

bool RobotLinkClient::PanTiltWithinLimits(double pan_rad, double tilt_rad) const {
  return pan_rad >= capabilities_.pan_min_rad && pan_rad <= capabilities_.pan_max_rad &&
         tilt_rad >= capabilities_.tilt_min_rad && tilt_rad <= capabilities_.tilt_max_rad;
}

avs::v1::AckStatus RobotLinkClient::ConvertProcessView(const avs::v1::ProcessView& view,
                                                       control::ControlCommand* c) const {
  if (!capabilities_.detector || !capabilities_.pan_tilt) return avs::v1::ACK_STATUS_REJECTED_UNSUPPORTED;
  if (!view.has_pose() || !PanTiltWithinLimits(view.pan_rad(), view.tilt_rad()) ||
      view.labels_size() > control::LabelSet::kMax) {
    return avs::v1::ACK_STATUS_REJECTED_INVALID;
  }
  const std::vector<std::string>& known = capabilities_.detector_labels;
  control::LabelSet& labels = c->labels;
  labels.count = 0;
  if (view.labels_size() == 0) {  // every label the detector knows
    for (size_t i = 0; i < known.size() && labels.count < control::LabelSet::kMax; ++i) {
      labels.ids[labels.count++] = static_cast<uint16_t>(i);
    }
  }
  for (const std::string& label : view.labels()) {
    const auto it = std::find(known.begin(), known.end(), label);
    if (it == known.end()) return avs::v1::ACK_STATUS_REJECTED_UNSUPPORTED;  // no model for it
    const auto id = static_cast<uint16_t>(it - known.begin());
    if (std::find(labels.ids.begin(), labels.ids.begin() + labels.count, id) == labels.ids.begin() + labels.count) {
      labels.ids[labels.count++] = id;
    }
  }
  c->odom_in_map = map_to_odom_;
  if (view.has_map_to_odom()) {
    c->odom_in_map = {view.map_to_odom().pose().x(), view.map_to_odom().pose().y(), view.map_to_odom().pose().yaw()};
  }
  c->kind = CommandKind::kProcessView;
  c->waypoint_count = 1;
  c->waypoints_odom[0] = MapToOdom(c->odom_in_map, view.pose().x(), view.pose().y(), view.pose().yaw());
  c->align_yaw = true;
  c->pan_rad = view.pan_rad();
  c->tilt_rad = view.tilt_rad();
  c->view_id = view.view_id();
  return avs::v1::ACK_STATUS_ACCEPTED;
}

void RobotLinkClient::HandleServerMessage(const avs::v1::ConnectResponse& message,
                                          std::deque<avs::v1::ConnectRequest>* out) {
  if (!common::AllFinite(message)) {
    stats_.server_messages_rejected++;
    return;
  }
  switch (message.message_case()) {
    case avs::v1::ConnectResponse::kCommand: {
      const avs::v1::Command& command = message.command();
      Record(recorder::kCommandTopic, command);
      control::ControlCommand converted;
      avs::v1::AckStatus status = Validate(command, &converted);
      if (status == avs::v1::ACK_STATUS_ACCEPTED && !to_loop_->TryPush(converted)) {
        status = avs::v1::ACK_STATUS_REJECTED_BUSY;
      }
      if (status == avs::v1::ACK_STATUS_ACCEPTED) {
        stats_.commands_accepted++;
        if (command.id() != 0) seen_command_ids_.insert(command.id());
      } else if (status == avs::v1::ACK_STATUS_REJECTED_STALE) {
        stats_.commands_stale++;
      } else {
        stats_.commands_rejected++;
      }
      avs::v1::ConnectRequest ack;
      *ack.mutable_command_ack()->mutable_header()->mutable_stamp() = RobotStamp(clock_->Now());
      ack.mutable_command_ack()->set_command_id(command.id());
      ack.mutable_command_ack()->set_status(status);
      Record(recorder::kAckTopic, ack.command_ack());
      out->push_back(std::move(ack));
      break;
    }
    case avs::v1::ConnectResponse::kMapToOdom:
      Record(recorder::kMapToOdomTopic, message.map_to_odom());
      map_to_odom_ = {message.map_to_odom().pose().x(), message.map_to_odom().pose().y(),
                      message.map_to_odom().pose().yaw()};
      break;
    default:
      break;
  }
}

void RobotLinkClient::Session(avs::v1::RobotLink::Stub* stub) {
  grpc::ClientContext context;
  std::unique_ptr<grpc::ClientReaderWriter<avs::v1::ConnectRequest, avs::v1::ConnectResponse>> stream =
      stub->Connect(&context);
  avs::v1::ConnectRequest hello;
  *hello.mutable_hello() = hello_;
  *hello.mutable_hello()->mutable_stamp() = RobotStamp(clock_->Now());
  hello.mutable_hello()->set_heartbeat_period_s(config_.heartbeat_period_s);
  if (!stream->Write(hello)) {
    stream->Finish();
    return;
  }

  std::mutex inbox_mu;
  std::condition_variable inbox_cv;
  std::deque<avs::v1::ConnectResponse> inbox;
  bool reader_done = false;
  std::thread reader([&] {
    avs::v1::ConnectResponse message;
    while (stream->Read(&message)) {
      last_server_wall_s_.store(ControlLoop::Now());
      health_->last_server_message_s.store(clock_->Now());
      std::lock_guard<std::mutex> lock(inbox_mu);
      inbox.push_back(std::move(message));
      inbox_cv.notify_one();
    }
    std::lock_guard<std::mutex> lock(inbox_mu);
    reader_done = true;
    inbox_cv.notify_one();
  });
  auto end_session = [&] {
    connected_ = false;
    context.TryCancel();
    reader.join();
    grpc::Status status = stream->Finish();
    if (!status.ok() && status.error_code() != grpc::StatusCode::CANCELLED) {
      std::fprintf(stderr, "avs-onboard: link closed: %s (%d)\n", status.error_message().c_str(),
                   static_cast<int>(status.error_code()));
    }
  };

  // Wait for the Welcome.
  {
    std::unique_lock<std::mutex> lock(inbox_mu);
    inbox_cv.wait_for(lock, std::chrono::seconds(3), [&] { return reader_done || !inbox.empty(); });
    if (inbox.empty() || !inbox.front().has_welcome()) {
      lock.unlock();
      end_session();
      return;
    }
    const avs::v1::Welcome& welcome = inbox.front().welcome();
    std::lock_guard<std::mutex> state_lock(mu_);
    if (welcome.session_id() != session_id_) seen_command_ids_.clear();  // a new server session reuses ids
    session_id_ = welcome.session_id();
    // Resend nothing the server already holds.
    while (!telemetry_.empty() && telemetry_.front().sequence() <= welcome.last_sequence()) telemetry_.pop_front();
    inbox.pop_front();
  }
  connected_ = true;
  stats_.connects++;
  std::fprintf(stderr, "avs-onboard: connected to %s (%s)\n", config_.server_address.c_str(), session_id().c_str());

  double next_heartbeat = 0;
  uint64_t sent = 0;
  while (running_) {
    std::deque<avs::v1::ConnectResponse> received;
    bool done = false;
    {
      std::unique_lock<std::mutex> lock(inbox_mu);
      inbox_cv.wait_for(lock, std::chrono::milliseconds(5), [&] { return reader_done || !inbox.empty(); });
      received.swap(inbox);
      done = reader_done;
    }
    // This session's acks and heartbeat go first: the server waits for acks with a
    // deadline. Then results, which wait across reconnects until written, then a
    // bounded batch of telemetry, so a backlog never holds an ack back for long.
    std::deque<avs::v1::ConnectRequest> out;
    for (const auto& message : received) HandleServerMessage(message, &out);
    DrainLoop();
    const double now = ControlLoop::Now();  // wall
    if (now >= next_heartbeat) {
      next_heartbeat = now + config_.heartbeat_period_s;
      avs::v1::ConnectRequest hb;
      *hb.mutable_heartbeat()->mutable_stamp() = RobotStamp(clock_->Now());
      hb.mutable_heartbeat()->set_sent(sent);
      out.push_back(std::move(hb));
    }
    bool write_failed = false;
    auto write_all = [&](std::deque<avs::v1::ConnectRequest>& queue) {
      while (!write_failed && !queue.empty()) {
        if (!stream->Write(queue.front())) {
          write_failed = true;
          return;
        }
        ++sent;
        queue.pop_front();
      }
    };
    write_all(out);
    write_all(unsent_results_);
    if (!write_failed) write_failed = !WriteTelemetryBatch(stream.get(), &sent);
    if (write_failed || done) break;
    if (now - last_server_wall_s_.load() > config_.server_timeout_s) {
      std::fprintf(stderr, "avs-onboard: server silent for %.1f s, reconnecting\n", config_.server_timeout_s);
      break;
    }
  }
  end_session();
}

bool RobotLinkClient::WriteTelemetryBatch(
    grpc::ClientReaderWriter<avs::v1::ConnectRequest, avs::v1::ConnectResponse>* stream, uint64_t* sent) {
  std::deque<avs::v1::Telemetry> batch;
  {
    std::lock_guard<std::mutex> lock(mu_);
    while (!telemetry_.empty() && batch.size() < kTelemetryPerWrite) {
      batch.push_back(std::move(telemetry_.front()));
      telemetry_.pop_front();
    }
  }
  avs::v1::ConnectRequest m;
  while (!batch.empty()) {
    *m.mutable_telemetry() = batch.front();
    if (!stream->Write(m)) {
      // Back to the front of the buffer, oldest first: the next session sends them
      // (the server's Welcome tells which it already holds).
      std::lock_guard<std::mutex> lock(mu_);
      while (!batch.empty()) {
        telemetry_.push_front(std::move(batch.back()));
        batch.pop_back();
      }
      return false;
    }
    stats_.telemetry_sent++;
    ++*sent;
    batch.pop_front();
  }
  return true;
}

void RobotLinkClient::Run() {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(static_cast<int>(config_.max_message_bytes));
  args.SetMaxSendMessageSize(static_cast<int>(config_.max_message_bytes));
  args.SetInt(GRPC_ARG_INITIAL_RECONNECT_BACKOFF_MS, static_cast<int>(config_.reconnect_initial_s * 1000));
  args.SetInt(GRPC_ARG_MIN_RECONNECT_BACKOFF_MS, static_cast<int>(config_.reconnect_initial_s * 1000));
  args.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS, static_cast<int>(config_.reconnect_max_s * 1000));
  std::minstd_rand jitter(static_cast<unsigned>(std::hash<std::string>{}(hello_.robot_id())));
  double backoff = config_.reconnect_initial_s;
  while (running_) {
    const uint64_t connects_before = stats_.connects.load();
    {
      // A fresh channel per attempt: our backoff alone paces reconnection, not
      // the channel's own (which would stack on top of it).
      auto channel = grpc::CreateCustomChannel(config_.server_address, grpc::InsecureChannelCredentials(), args);
      auto stub = avs::v1::RobotLink::NewStub(channel);
      Session(stub.get());
    }
    if (!running_) break;
    if (stats_.connects.load() != connects_before) backoff = config_.reconnect_initial_s;
    // Sleep with jitter (±20 %), draining the loop's status so it never backs up.
    const double delay = backoff * (0.8 + 0.4 * (jitter() % 1000) / 1000.0);
    const double until = ControlLoop::Now() + delay;
    while (running_ && ControlLoop::Now() < until) {
      DrainLoop();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    backoff = std::min(backoff * 2, config_.reconnect_max_s);
  }
}

}  // namespace avs::onboard::link
