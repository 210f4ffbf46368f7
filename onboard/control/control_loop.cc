#include "onboard/control/control_loop.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace avs::onboard::control {
namespace {

constexpr double kPi = 3.14159265358979323846;

double WrapAngle(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

double Clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// Moves `current` towards `target` by at most `step`.
double Ramp(double current, double target, double step) {
  return current + Clamp(target - current, -step, step);
}

}  // namespace

ControlLoop::ControlLoop(const ControlConfig& config, BaseInterface* base, LaserInterface* laser, LinkHealth* link,
                         common::SpscQueue<ControlCommand>* commands, common::SpscQueue<CommandDone>* done,
                         common::SpscQueue<StatusSample>* status)
    : config_(config), base_(base), laser_(laser), link_(link), commands_(commands), done_(done), status_(status) {}

double ControlLoop::Now() { return LoopClock::MonotonicNow(); }

void ControlLoop::Odometry(const WheelFeedback& feedback) {
  if (!have_wheels_) {
    last_left_rad_ = feedback.left_rad;
    last_right_rad_ = feedback.right_rad;
    have_wheels_ = true;
    return;
  }
  const double dl = (feedback.left_rad - last_left_rad_) * config_.wheel_radius_m;
  const double dr = (feedback.right_rad - last_right_rad_) * config_.wheel_radius_m;
  last_left_rad_ = feedback.left_rad;
  last_right_rad_ = feedback.right_rad;
  const double ds = 0.5 * (dl + dr);
  const double dyaw = (dr - dl) / config_.track_width_m;
  // Midpoint integration of the unicycle model.
  const double mid = pose_.yaw + 0.5 * dyaw;
  pose_.x += ds * std::cos(mid);
  pose_.y += ds * std::sin(mid);
  pose_.yaw = WrapAngle(pose_.yaw + dyaw);
  distance_m_ += std::abs(ds);
  v_meas_ = 0.5 * (feedback.left_radps + feedback.right_radps) * config_.wheel_radius_m;
  w_meas_ = (feedback.right_radps - feedback.left_radps) * config_.wheel_radius_m / config_.track_width_m;
}

void ControlLoop::ScanToPoints() noexcept {
  // Laser returns in the odom frame (so they stay put while the robot moves
  // until the next scan), keeping only those that can matter within the
  // avoidance horizon (the farthest a path can reach in it plus the margin).
  const double c = std::cos(scan_.mount_yaw_rad), s = std::sin(scan_.mount_yaw_rad);
  const double keep = config_.robot_radius_m + config_.safety_margin_m;
  const double reach = config_.avoidance_horizon_m + keep + 0.5;
  const double pc = std::cos(pose_.yaw), ps = std::sin(pose_.yaw);
  scan_point_count_ = 0;
  for (int i = 0; i < scan_.count; ++i) {
    float r = scan_.ranges_m[i];
    // -inf (REP-117: closer than range_min) is an obstacle at the laser; +inf and
    // NaN are no return.
    if (r == -std::numeric_limits<float>::infinity() || (std::isfinite(r) && r < scan_.range_min_m)) {
      r = scan_.range_min_m;
    }
    if (!std::isfinite(r)) continue;
    const double a = scan_.angle_min_rad + i * scan_.angle_increment_rad;
    const double lx = r * std::cos(a), ly = r * std::sin(a);
    const double x = scan_.mount_x_m + c * lx - s * ly;
    const double y = scan_.mount_y_m + s * lx + c * ly;
    if (x * x + y * y > reach * reach) continue;
    scan_points_[scan_point_count_++] = {pose_.x + pc * x - ps * y, pose_.y + ps * x + pc * y};
  }
}

void ControlLoop::PointsToBase() noexcept {
  const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
  for (int i = 0; i < scan_point_count_; ++i) {
    const double dx = scan_points_[i].x - pose_.x, dy = scan_points_[i].y - pose_.y;
    points_[i] = {c * dx + s * dy, -s * dx + c * dy};
  }
  point_count_ = scan_point_count_;
}

double ControlLoop::FreeArcLength(double curvature, int* blocker, double yaw_rad) const noexcept {
  // How far the robot can drive forward along the arc of `curvature` (1/m,
  // positive = left) from its current pose before any laser return enters the
  // circle of robot_radius_m + safety_margin_m around its centre. Closed form per
  // point (the curvature-velocity method, Simmons 1996): the centre moves on a
  // circle of radius R about C = (0, R); a point P at distance ρ from C is within
  // `keep` of the robot where cos(ψ − φ) ≥ (R² + ρ² − keep²) / (2Rρ).
  // A point already inside the margin blocks only motion towards it (it must be
  // possible to back off an obstacle that odometry drift brought too close).
  const double keep = config_.robot_radius_m + config_.safety_margin_m;
  const double limit = config_.avoidance_horizon_m;
  double free = limit;
  int limiting = -1;
  const bool left = curvature >= 0;
  const double k = std::abs(curvature);
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  for (int i = 0; i < point_count_; ++i) {
    // The centre moves at least as far as the straight line to within `keep` of
    // a point: one farther than free + keep cannot limit the arc.
    const double d2 = points_[i].x * points_[i].x + points_[i].y * points_[i].y;
    const double reach = free + keep;
    if (d2 >= reach * reach) continue;
    // In the frame of the robot turned by yaw_rad.
    const double x = cy * points_[i].x + sy * points_[i].y, py = -sy * points_[i].x + cy * points_[i].y;
    const double y = left ? py : -py;  // mirror right turns onto left ones
    if (x * x + y * y < keep * keep) {
      if (x > 0) {
        if (blocker != nullptr) *blocker = i;
        return 0.0;
      }
      continue;
    }
    double s_hit;
    if (k < 1e-3) {
      if (std::abs(y) >= keep || x <= 0) continue;
      s_hit = x - std::sqrt(keep * keep - y * y);
    } else {
      const double R = 1.0 / k;
      const double rho = std::hypot(x, y - R);
      const double c0 = (R * R + rho * rho - keep * keep) / (2 * R * rho);
      if (c0 >= 1.0) continue;  // the circle never comes within keep of it
      const double half = c0 <= -1.0 ? kPi : std::acos(c0);
      const double phi = std::atan2(y - R, x);
      // The robot starts at ψ = −π/2 and moves counter-clockwise.
      double delta = phi - half + kPi / 2;
      delta = std::fmod(delta, 2 * kPi);
      if (delta < 0) delta += 2 * kPi;
      s_hit = R * delta;
    }
    if (s_hit < free) {
      free = s_hit;
      limiting = i;
    }
  }
  if (blocker != nullptr) *blocker = limiting;
  return std::max(0.0, free);
}

double ControlLoop::SafeSpeed(double free_m) const noexcept {
  // Fastest speed from which the robot still stops within `free_m`, allowing one
  // cycle of reaction.
  const double a = config_.max_linear_accel_mps2;
  const double t = 1.0 / config_.rate_hz;
  const double v = -a * t + std::sqrt(a * a * t * t + 2 * a * free_m);
  return std::max(0.0, v);
}

namespace {
constexpr int kMaxEscapes = 3;           // per command
constexpr double kEscapeSpeedMps = 0.15;  // the straight drive out
// A goal nearer than this along the path is not escaped towards: a robot stuck that
// close to its goal is stuck by it (a view or frontier pose tucked into a corner),
// and turning away frees nothing but the way back in — it ends BLOCKED as before.
constexpr double kEscapeMinPathM = 1.0;
}  // namespace

double ControlLoop::RemainingPathM() const noexcept {
  double length = 0;
  double x = pose_.x, y = pose_.y;
  for (int i = next_waypoint_; i < active_.waypoint_count; ++i) {
    const Pose2& w = active_.waypoints_odom[static_cast<size_t>(i)];
    length += std::hypot(w.x - x, w.y - y);
    x = w.x;
    y = w.y;
  }
  return length;
}

double ControlLoop::EscapeTurn(double w_des, double now_s) noexcept {
  // Turning towards the path (w_des) frees nothing when the path runs past a return
  // at the margin beside the robot (a chair's corner by the way out of a gap between
  // chair, desk and wall): every forward arc starts towards a return ahead of abeam,
  // pure pursuit asks for almost no turn, and the robot would stand there until
  // BLOCKED. A recovery, not a reflex — it starts only when
  //   - the robot has been obstacle-stopped for escape_after_s (one that a turn
  //     towards the path frees sooner, the usual case by a door post, drives as it
  //     always did),
  //   - at least kEscapeMinPathM of path remains, and
  //   - the nearest return at the margin ahead lies 25° or more to the side (not an
  //     obstacle across the way):
  // turn on the spot, at half the turn-rate limit, to the side needing the smaller
  // turn until a straight drive of the robot's radius is free (the path's side first
  // on a tie), then drive that far straight out (Step, 3b: both override the path
  // follower, which would turn the robot straight back). At most kMaxEscapes per
  // command, and the blocked timer runs on while turning, so a robot that cannot get
  // out still ends BLOCKED. No heading within half a turn frees a way: towards the
  // path as before.
  const bool stuck = blocked_since_s_ >= 0 && now_s - blocked_since_s_ >= config_.escape_after_s;
  const bool may_begin = stuck && escape_dir_ == 0 && escape_drive_m_ <= 0 && escapes_ < kMaxEscapes;
  if (may_begin && RemainingPathM() >= kEscapeMinPathM) {
    const double edge = config_.robot_radius_m + config_.safety_margin_m + 0.02;
    int nearest = -1;
    double nearest_d2 = edge * edge;
    for (int i = 0; i < point_count_; ++i) {
      const double d2 = points_[i].x * points_[i].x + points_[i].y * points_[i].y;
      if (points_[i].x > 0 && d2 < nearest_d2) {
        nearest_d2 = d2;
        nearest = i;
      }
    }
    // tan 25° = 0.466: within 25° of ahead.
    if (nearest < 0 || std::abs(points_[nearest].y) < 0.466 * points_[nearest].x) return w_des;
    const int first = w_des < 0 ? -1 : 1;
    constexpr double kStep = kPi / 9;  // 20°
    for (int j = 1; j <= 9 && escape_dir_ == 0; ++j) {
      for (int side : {first, -first}) {
        if (FreeArcLength(0.0, nullptr, side * j * kStep) >= config_.robot_radius_m) {
          escape_dir_ = side;
          ++escapes_;
          break;
        }
      }
    }
  }
  return escape_dir_ != 0 ? EscapeTurnRate() : w_des;
}

void ControlLoop::Avoid(double v_des, double w_des, double now_s, double* v, double* w) noexcept {
  // Local obstacle avoidance: among arcs near the path follower's, the one that
  // best trades speed against deviation; turning in place is always safe (the
  // body is a circle). No laser: no avoidance (the laser watchdog stops the robot).
  *v = v_des;
  *w = w_des;
  if (v_des <= 1e-3 || laser_ == nullptr) return;
  const double k_des = w_des / v_des;
  constexpr double kOffsets[] = {0, 0.25, -0.25, 0.5, -0.5, 0.8, -0.8, 1.2, -1.2, 1.8, -1.8, 2.5, -2.5};
  double best_score = -1e18;
  for (double offset : kOffsets) {
    const double k = k_des + offset;
    const double free = FreeArcLength(k);
    double speed = std::min(v_des, SafeSpeed(free));
    // Respect the turn-rate limit on this arc.
    if (std::abs(k) > 1e-6) speed = std::min(speed, config_.max_angular_radps / std::abs(k));
    // Speed, closeness to the path's arc, and room ahead (so the robot swerves
    // early instead of braking late in front of an obstacle).
    const double score = speed / v_des - config_.avoidance_deviation_weight * std::abs(offset) +
                         config_.avoidance_clearance_weight * free / config_.avoidance_horizon_m;
    if (score > best_score) {
      best_score = score;
      *v = speed;
      *w = speed * k;
    }
  }
  if (*v < 0.02) {  // boxed in ahead: turn on the spot (EscapeTurn)
    *v = 0;
    *w = EscapeTurn(w_des, now_s);
  }
}

void ControlLoop::Finish(CommandOutcome outcome, double now_s, const StopReason& reason) noexcept {
  if (!have_active_) return;
  CommandDone done;
  done.id = active_.id;
  done.outcome = outcome;
  done.stamp_s = now_s;
  done.pose_odom = pose_;
  done.reason = reason;
  if (reason.cause != StopCause::kNone) stops_[static_cast<int>(reason.cause)].fetch_add(1, std::memory_order_relaxed);
  done_->TryPush(done);  // a full queue only loses the report, never safety
  have_active_ = false;
}

double ControlLoop::LinkSilentWallS(double now_s) const noexcept {
  return clock_->WallSeconds(now_s - link_->last_server_message_s.load(std::memory_order_relaxed));
}

StopReason ControlLoop::ReasonAt(StopCause cause, double now_s) const noexcept {
  StopReason r;
  r.cause = cause;
  r.link_silent_wall_s = LinkSilentWallS(now_s);
  r.scan_age_s = scan_received_s_ < -1e8 ? -1.0 : now_s - scan_received_s_;
  r.time_scale = clock_->time_scale();
  r.keep_m = config_.robot_radius_m + config_.safety_margin_m;
  return r;
}

StopReason ControlLoop::BlockedReason(double now_s, double v_des, double w_des) const noexcept {
  StopReason r = ReasonAt(StopCause::kBlocked, now_s);
  r.value = now_s - blocked_since_s_;
  r.limit = config_.blocked_timeout_s;
  int blocker = -1;
  r.free_path_m = FreeArcLength(v_des > 1e-3 ? w_des / v_des : 0.0, &blocker);
  if (blocker >= 0 && r.free_path_m <= 0) {
    // Already within the margin of something ahead: name the nearest such return.
    double best = 1e18;
    for (int i = 0; i < point_count_; ++i) {
      const double d2 = points_[i].x * points_[i].x + points_[i].y * points_[i].y;
      if (points_[i].x > 0 && d2 < best) {
        best = d2;
        blocker = i;
      }
    }
  }
  if (blocker >= 0) {
    r.obstacle_found = true;
    r.obstacle_x_m = points_[blocker].x;
    r.obstacle_y_m = points_[blocker].y;
  }
  return r;
}

bool ControlLoop::Still() const noexcept { return std::abs(v_meas_) < 0.02 && std::abs(w_meas_) < 0.05; }

bool ControlLoop::PanTiltReady() const noexcept {
  if (ports_.pan_tilt == nullptr) return true;  // nothing to point
  // A reading of the current target (not of the previous one).
  return pan_tilt_io_ == IoResult::kOk && pan_tilt_state_.in_position && !pan_tilt_state_.fault &&
         std::abs(pan_tilt_state_.pan_rad - pan_target_) < 0.01 &&
         std::abs(pan_tilt_state_.tilt_rad - tilt_target_) < 0.01;
}

void ControlLoop::Activate(const ControlCommand& command) noexcept {
  active_ = command;
  have_active_ = true;
  next_waypoint_ = 0;
  turning_in_place_ = false;
  escape_dir_ = 0;
  escape_drive_m_ = 0;
  escapes_ = 0;
  blocked_since_s_ = -1;
  view_phase_ = ViewPhase::kDrive;
  settled_since_s_ = -1;
  if (command.kind == CommandKind::kSetPanTilt) {
    pan_target_ = command.pan_rad;
    tilt_target_ = command.tilt_rad;
  }
}

void ControlLoop::Follow(double now_s, double* v, double* w) noexcept {
  *v = 0;
  *w = 0;
  if (!have_active_) return;
  switch (active_.kind) {
    case CommandKind::kStop:
      if (Still()) Finish(CommandOutcome::kSucceeded, now_s);
      return;
    case CommandKind::kSetPanTilt:
      if (Still() && PanTiltReady()) Finish(CommandOutcome::kSucceeded, now_s);
      return;
    case CommandKind::kFollowPath:
      if (active_.waypoint_count > 0 && Track(v, w)) Finish(CommandOutcome::kSucceeded, now_s);
      return;
    case CommandKind::kProcessView:
      ProcessView(now_s, v, w);
      return;
    case CommandKind::kNone:
      return;
  }
}

bool ControlLoop::Track(double* v, double* w) noexcept {
  *v = 0;
  *w = 0;
  const double tolerance = active_.goal_tolerance_m > 0 ? active_.goal_tolerance_m : config_.goal_tolerance_m;
  const double max_v = active_.max_speed_mps > 0 ? std::min(active_.max_speed_mps, config_.max_linear_mps)
                                                 : config_.max_linear_mps;
  const Pose2& goal = active_.waypoints_odom[active_.waypoint_count - 1];
  const double goal_dist = std::hypot(goal.x - pose_.x, goal.y - pose_.y);
  if (goal_dist < tolerance) {
    const double yaw_err = WrapAngle(goal.yaw - pose_.yaw);
    if (!active_.align_yaw || std::abs(yaw_err) < config_.yaw_tolerance_rad) return true;
    *w = Clamp(config_.heading_gain * yaw_err, -config_.max_angular_radps, config_.max_angular_radps);
    return false;
  }
  // Pure pursuit: the carrot is the first waypoint at least a lookahead away.
  while (next_waypoint_ < active_.waypoint_count - 1) {
    const Pose2& p = active_.waypoints_odom[next_waypoint_];
    if (std::hypot(p.x - pose_.x, p.y - pose_.y) >= config_.lookahead_m) break;
    ++next_waypoint_;
  }
  const Pose2& carrot = active_.waypoints_odom[next_waypoint_];
  const double dx = carrot.x - pose_.x, dy = carrot.y - pose_.y;
  const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  const double heading_err = std::atan2(ly, lx);
  // Turn on the spot when the path lies well to the side (hysteresis: keep
  // turning until nearly aligned, so the robot does not swing wide at corners
  // and doors).
  if (std::abs(heading_err) > kPi / 3) turning_in_place_ = true;
  if (std::abs(heading_err) < config_.turn_in_place_rad) turning_in_place_ = false;
  if (turning_in_place_) {
    // Turn in place towards the path first.
    *w = Clamp(config_.heading_gain * heading_err, -config_.max_angular_radps, config_.max_angular_radps);
    return false;
  }
  const double l2 = std::max(lx * lx + ly * ly, 1e-6);
  const double curvature = 2 * ly / l2;
  *v = max_v * std::min(1.0, goal_dist / 0.5 + 0.2);
  *w = Clamp(*v * curvature, -config_.max_angular_radps, config_.max_angular_radps);
  // Keep curvature when the turn rate saturates.
  if (std::abs(curvature) > 1e-6) *v = std::min(*v, std::abs(*w / curvature));
  return false;
}

void ControlLoop::ProcessView(double now_s, double* v, double* w) noexcept {
  // §VII-A PROCESSVIEW: move to the viewpoint (the straight path of the
  // command, the yaw of the view), point the camera, let everything settle,
  // then capture and detect on the perception thread.
  if (view_phase_ == ViewPhase::kDrive) {
    if (!Track(v, w)) return;
    view_phase_ = ViewPhase::kSettle;
    view_arrived_s_ = now_s;
    settled_since_s_ = -1;
    pan_target_ = active_.pan_rad;
    tilt_target_ = active_.tilt_rad;
    return;
  }
  if (now_s - view_arrived_s_ > config_.view_timeout_s) {
    StopReason r =
        ReasonAt(view_phase_ == ViewPhase::kCapture ? StopCause::kViewNoAnswer : StopCause::kViewNotSettled, now_s);
    r.value = now_s - view_arrived_s_;
    r.limit = config_.view_timeout_s;
    r.code = (Still() ? kViewBaseStill : 0U) | (PanTiltReady() ? kViewPanTiltReady : 0U);
    Finish(CommandOutcome::kTimedOut, now_s, r);
    return;
  }
  if (view_phase_ == ViewPhase::kCapture) return;  // holding still until CaptureDone
  if (!Still() || !PanTiltReady()) {
    settled_since_s_ = -1;
    return;
  }
  if (settled_since_s_ < 0) settled_since_s_ = now_s;
  if (now_s - settled_since_s_ < config_.view_settle_s) return;
  if (ports_.capture_requests == nullptr) {  // no camera (the link rejects such views)
    Finish(CommandOutcome::kFailed, now_s, ReasonAt(StopCause::kViewNoCamera, now_s));
    return;
  }
  CaptureRequest request;
  request.command_id = active_.id;
  request.view_id = active_.view_id;
  request.stamp_s = now_s;
  request.pose_odom = pose_;
  request.pan_rad = ports_.pan_tilt != nullptr ? pan_tilt_state_.pan_rad : pan_target_;
  request.tilt_rad = ports_.pan_tilt != nullptr ? pan_tilt_state_.tilt_rad : tilt_target_;
  request.odom_in_map = active_.odom_in_map;
  request.labels = active_.labels;
  if (ports_.capture_requests->TryPush(request)) view_phase_ = ViewPhase::kCapture;  // else: next cycle
}

void ControlLoop::ReceiveCaptures(double now_s) noexcept {
  if (ports_.captures_done == nullptr) return;
  while (ports_.captures_done->TryPop(&capture_)) {
    // Only the active view's answer counts: a preempted view's comes too late.
    if (have_active_ && active_.kind == CommandKind::kProcessView && view_phase_ == ViewPhase::kCapture &&
        capture_.command_id == active_.id) {
      if (capture_.ok) {
        Finish(CommandOutcome::kSucceeded, now_s);
      } else {
        Finish(CommandOutcome::kFailed, now_s, ReasonAt(StopCause::kViewCaptureFailed, now_s));
      }
    }
  }
}

void ControlLoop::Step(double now_s) noexcept {
  const double period = 1.0 / config_.rate_hz;
  ++cycles_;
  // 1. Read.
  const IoResult base_io = base_->Read(now_s, period, &feedback_);
  const bool base_ok = base_io == IoResult::kOk;
  if (base_ok) Odometry(feedback_);
  if (ports_.poses != nullptr) ports_.poses->Push(now_s, pose_);
  const bool scan_fresh = laser_ != nullptr && laser_->Read(now_s, &scan_) == IoResult::kOk;
  if (scan_fresh) scan_received_s_ = now_s;
  if (ports_.pan_tilt != nullptr) pan_tilt_io_ = ports_.pan_tilt->Read(now_s, &pan_tilt_state_);

  // 2. Newest command preempts the active one; then the perception's answers.
  while (commands_->TryPop(&incoming_)) {
    if (have_active_) Finish(CommandOutcome::kPreempted, now_s);
    Activate(incoming_);
  }
  ReceiveCaptures(now_s);

  // 3. Path following.
  double v = 0, w = 0;
  Follow(now_s, &v, &w);

  // 4. Obstacle avoidance: steer around what the laser sees, and never faster
  // than the robot can stop before the safety margin on the arc it drives.
  if (scan_fresh) ScanToPoints();
  PointsToBase();
  const bool moving_command =
      have_active_ && (active_.kind == CommandKind::kFollowPath || active_.kind == CommandKind::kProcessView);
  // 3b. Escaping a return at the margin beside the robot (EscapeTurn): turn until a
  // straight drive is free, then drive it, whatever the path follower wants.
  const bool escape_turning = moving_command && escape_dir_ != 0;
  if (escape_turning) {
    if (FreeArcLength(0.0) >= config_.robot_radius_m) {
      escape_dir_ = 0;
      escape_drive_m_ = config_.robot_radius_m;
    } else {
      v = 0;
      w = EscapeTurnRate();
    }
  }
  if (moving_command && escape_drive_m_ > 0) {
    v = std::min(kEscapeSpeedMps, config_.max_linear_mps);
    w = 0;
    escape_drive_m_ -= std::abs(v_meas_) / config_.rate_hz;
  }
  double v_avoid = v, w_avoid = w;
  Avoid(v, w, now_s, &v_avoid, &w_avoid);
  if (v_avoid < 0.02) escape_drive_m_ = 0;  // the straight way out closed again
  const bool obstacle_stop = (v > 0.02 && v_avoid < 0.02) || escape_turning;
  const double v_des = v, w_des = w;
  v = v_avoid;
  w = w_avoid;
  if (obstacle_stop && moving_command) {
    if (blocked_since_s_ < 0) blocked_since_s_ = now_s;
    if (now_s - blocked_since_s_ > config_.blocked_timeout_s) {
      Finish(CommandOutcome::kBlocked, now_s, BlockedReason(now_s, v_des, w_des));
    }
  } else {
    blocked_since_s_ = -1;
  }

  // 5. Watchdogs. Link silence in wall seconds (LoopClock).
  const double link_silent_s = LinkSilentWallS(now_s);
  const bool link_timeout = link_silent_s > config_.link_timeout_s;
  const bool laser_stale = laser_ != nullptr && now_s - scan_received_s_ > config_.laser_timeout_s;
  // Before the first scan (the laser is still starting) the robot holds still
  // but keeps its command; a laser that never delivers ends it after a grace.
  if (first_cycle_s_ < 0) first_cycle_s_ = now_s;
  const bool laser_starting = laser_ != nullptr && scan_received_s_ < -1e8 &&
                              now_s - first_cycle_s_ < config_.laser_startup_grace_s;
  const bool heartbeat_lost = feedback_.heartbeat_lost;
  const bool base_io_error = base_io == IoResult::kError;
  const bool fault = feedback_.fault || base_io_error;
  const bool quick_stop = heartbeat_lost || fault;
  // A drive stop ends the command active when it comes. While the base then
  // resets a transient communication fault by itself, later commands are held
  // at zero velocity (like drives still coming up) instead of being aborted;
  // a fault that needs a person, or a recovery that gives up, aborts them.
  const bool drive_stop_onset = quick_stop && !drive_stop_prev_;
  drive_stop_prev_ = quick_stop;
  const bool drive_recovering = feedback_.fault_recovering && !base_io_error;
  const bool drive_abort = quick_stop && (drive_stop_onset || !drive_recovering);
  // A short link outage only pauses the path (the server's session resumes);
  // a long one, a stale laser or a drive fault ends it.
  const bool link_lost = link_silent_s > config_.link_abort_s;
  if (link_timeout || laser_stale || quick_stop) {
    v = 0;
    w = 0;
    const bool laser_abort = laser_stale && !laser_starting;
    if (have_active_ && (active_.kind == CommandKind::kFollowPath || active_.kind == CommandKind::kProcessView) &&
        (link_lost || laser_abort || drive_abort)) {
      // The cause: the drives first (they stop the robot hardest), then the
      // laser, then the link; whatever else held this cycle goes in `also`.
      const auto held = static_cast<uint16_t>(
          (link_timeout ? kStopFlagLinkSilent : 0) | (link_lost ? kStopFlagLinkLost : 0) |
          (laser_stale ? kStopFlagLaserStale : 0) | (heartbeat_lost ? kStopFlagHeartbeatLost : 0) |
          (feedback_.fault ? kStopFlagDriveFault : 0) | (base_io_error ? kStopFlagBaseIoError : 0));
      StopCause cause = StopCause::kLinkLost;
      uint16_t covered = kStopFlagLinkSilent | kStopFlagLinkLost;
      if (drive_abort && heartbeat_lost) {
        cause = StopCause::kDriveHeartbeatLost;
        covered = kStopFlagHeartbeatLost;
      } else if (drive_abort && feedback_.fault) {
        cause = StopCause::kDriveFault;
        covered = kStopFlagDriveFault;
      } else if (drive_abort && base_io_error) {
        cause = StopCause::kBaseIoError;
        covered = kStopFlagBaseIoError;
      } else if (laser_abort) {
        cause = scan_received_s_ < -1e8 ? StopCause::kLaserNoScan : StopCause::kLaserStale;
        covered = kStopFlagLaserStale;
      }
      StopReason r = ReasonAt(cause, now_s);
      r.also = static_cast<uint16_t>(held & ~covered);
      r.code = feedback_.emcy_code;
      switch (cause) {
        case StopCause::kLinkLost:
          r.value = link_silent_s;
          r.limit = config_.link_abort_s;
          break;
        case StopCause::kLaserStale:
          r.value = now_s - scan_received_s_;
          r.limit = config_.laser_timeout_s;
          break;
        case StopCause::kLaserNoScan:
          r.value = now_s - first_cycle_s_;
          r.limit = config_.laser_startup_grace_s;
          break;
        default:
          break;
      }
      Finish(CommandOutcome::kAbortedSafety, now_s, r);
    }
  }
  // Drives still coming up (no feedback yet, or not yet enabled): hold still,
  // and keep the command for when they are (a drive that never comes up
  // reports a boot or enable timeout fault, which aborts it above).
  const bool base_not_ready = !base_ok || !feedback_.enabled;

  // 6. Acceleration limits (never delay a safety stop), then write.
  if (link_timeout || laser_stale || quick_stop || base_not_ready) {
    v_cmd_ = 0;
    w_cmd_ = 0;
  } else {
    v_cmd_ = Ramp(v_cmd_, v, config_.max_linear_accel_mps2 * period);
    w_cmd_ = Ramp(w_cmd_, w, config_.max_angular_accel_radps2 * period);
    // The safety invariant on the arc actually commanded after the ramps.
    if (laser_ != nullptr && v_cmd_ > 0) {
      const double k = w_cmd_ / v_cmd_;
      const double v_max = SafeSpeed(FreeArcLength(k));
      if (v_cmd_ > v_max) {
        v_cmd_ = v_max;
        w_cmd_ = v_max * k;
      }
    }
  }
  const double half_track = 0.5 * config_.track_width_m;
  const double left = (v_cmd_ - w_cmd_ * half_track) / config_.wheel_radius_m;
  const double right = (v_cmd_ + w_cmd_ * half_track) / config_.wheel_radius_m;
  base_->Write(now_s, period, left, right, quick_stop);
  if (ports_.pan_tilt != nullptr) ports_.pan_tilt->Write(now_s, pan_target_, tilt_target_);

  // 7. Status at the telemetry rate.
  if (now_s - last_status_s_ >= 1.0 / config_.telemetry_rate_hz) {
    last_status_s_ = now_s;
    sample_.stamp_s = now_s;
    sample_.pose_odom = pose_;
    sample_.linear_mps = v_meas_;
    sample_.angular_radps = w_meas_;
    sample_.distance_m = distance_m_;
    sample_.left_radps = feedback_.left_radps;
    sample_.right_radps = feedback_.right_radps;
    sample_.drives_enabled = feedback_.enabled;
    sample_.drive_fault = fault;
    sample_.emcy_code = feedback_.emcy_code;
    sample_.link_timeout = link_timeout;
    sample_.laser_stale = laser_stale;
    sample_.drive_heartbeat_lost = heartbeat_lost;
    sample_.obstacle_stop = obstacle_stop;
    sample_.closest_obstacle_m = static_cast<float>(laser_ != nullptr ? FreeArcLength(0.0) : 1e9);
    sample_.loop_overruns = overruns_.load(std::memory_order_relaxed);
    sample_.cycles = cycles_;
    status_->TryPush(sample_);
  }
}

void ControlLoop::Start() {
  running_ = true;
  thread_ = std::thread([this] { Run(); });
}

void ControlLoop::Stop() {
  if (!running_.exchange(false)) return;
  if (thread_.joinable()) thread_.join();
}

void ControlLoop::Run() {
  if (config_.realtime_priority > 0) {
    sched_param param{};
    param.sched_priority = config_.realtime_priority;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) != 0) {
      std::fprintf(stderr, "avs-onboard: warning: SCHED_FIFO not permitted; control loop runs at normal priority\n");
    }
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      std::fprintf(stderr, "avs-onboard: warning: mlockall not permitted; memory may page\n");
    }
  }
  // Deadlines in loop time (the loop runs at rate_hz of loop time, so at
  // rate_hz × time scale of wall time), absolute sleeps on CLOCK_MONOTONIC.
  const double period = 1.0 / config_.rate_hz;
  double next = clock_->Now();
  while (running_.load(std::memory_order_relaxed)) {
    Step(clock_->Now());
    next += period;
    const double now = clock_->Now();
    if (now > next) {
      overruns_.fetch_add(1, std::memory_order_relaxed);
      next = now;  // skip missed cycles instead of bursting
    }
    clock_->SleepUntil(next);
    const double late_s = LoopClock::MonotonicNow() - clock_->WallAt(next);
    wake_latency_.Record(static_cast<int64_t>(late_s * 1e9));
  }
  // Leave the base stopped.
  base_->Write(clock_->Now(), 1.0 / config_.rate_hz, 0, 0, false);
}

}  // namespace avs::onboard::control
