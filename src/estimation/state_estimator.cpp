#include "surface_teleop/estimation/state_estimator.h"

#include "surface_teleop/estimation/chi_square.h"

#include "../sim/config_check.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace surface_teleop
{
namespace estimation
{
namespace
{
namespace I = ErrorIndex;
// The drift variance the first fix after a gap catches up on: at most this long of its walk.
constexpr double kMaxDriftCatchUpS = 300.0;
// Measurements waiting for the IMU; more means the IMU has stopped: the oldest are dropped.
constexpr std::size_t kMaxPending = 64;
constexpr double kNever = -1e300;

ImuSample interpolate(const ImuSample& a, const ImuSample& b, double t_s)
{
  if (!(b.t_s > a.t_s))
    return a;
  const double alpha = std::clamp((t_s - a.t_s) / (b.t_s - a.t_s), 0.0, 1.0);
  ImuSample s;
  s.t_s = t_s;
  s.angular_velocity_rad_s =
      a.angular_velocity_rad_s + alpha * (b.angular_velocity_rad_s - a.angular_velocity_rad_s);
  s.specific_force_mps2 =
      a.specific_force_mps2 + alpha * (b.specific_force_mps2 - a.specific_force_mps2);
  return s;
}
}  // namespace

const char* healthName(Health health)
{
  switch (health)
  {
    case Health::kOk:
      return "OK";
    case Health::kDegraded:
      return "DEGRADED";
    case Health::kLost:
      return "LOST";
  }
  return "UNKNOWN";
}

StateEstimator::StateEstimator(const Config& config) : config_(config), ekf_(config.ekf)
{
  vo_gate_ = chiSquareQuantile(config.vo_gate_probability, 6);
  vo_without_height_gate_ = chiSquareQuantile(config.vo_gate_probability, 5);
  laser_gate_ = chiSquareQuantile(config.laser_gate_probability, 1);
  baro_gate_ = chiSquareQuantile(config.baro_gate_probability, 1);
  zero_velocity_gate_ = chiSquareQuantile(config.zero_velocity_gate_probability, 3);
  attitude_gate_ = chiSquareQuantile(config.attitude_gate_probability, 2);
  for (int k = 1; k <= 3; ++k)
    position_fix_gates_[k - 1] = chiSquareQuantile(config.position_fix_gate_probability, k);
}

void StateEstimator::initialize(const Eigen::Vector3d& position_m, double yaw_rad)
{
  FilterState s;
  s.position_m = position_m;
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  Eigen::Matrix<double, kErrorDim, 1> sigma;
  const Config& c = config_;
  sigma << Eigen::Vector3d::Constant(c.initial_position_std_m),
      Eigen::Vector3d::Constant(c.initial_velocity_std_mps), c.initial_tilt_std_rad,
      c.initial_tilt_std_rad, c.initial_yaw_std_rad,
      Eigen::Vector3d::Constant(c.initial_accel_bias_std_mps2),
      Eigen::Vector3d::Constant(c.initial_gyro_bias_std_rad_s), c.ekf.baro_bias_sigma_m,
      Eigen::Vector3d::Zero();  // the VO starts at the same take-off pose
  s.covariance = sigma.cwiseAbs2().asDiagonal();
  initial_state_ = s;
  initial_yaw_rad_ = yaw_rad;
  started_ = true;
  events_.clear();
  pending_.clear();
  leveling_sum_.setZero();
  leveling_count_ = 0;
  last_zero_velocity_t_s_ = kNever;
  last_vo_accepted_t_s_ = kNever;
  last_fix_accepted_t_s_ = kNever;
  vo_reported_lost_ = false;
  vo_loss_starts_s_.clear();
  consecutive_vo_rejections_ = 0;
  consecutive_zero_velocity_refusals_ = 0;
  vo_reanchor_pending_ = false;
  vo_noise_inflation_ = 1.0;
}

bool StateEstimator::addImu(const ImuSample& sample)
{
  if (!started_)
    return false;
  if (!events_.empty() && !(sample.t_s > events_.back().t_s))
  {
    ++counters_.imu_out_of_order;
    return false;
  }
  ++counters_.imu_samples;
  Event event;
  event.kind = Kind::kImu;
  event.t_s = sample.t_s;
  event.imu = sample;
  event.accepted = true;
  if (events_.empty())
  {
    if (leveling_count_ < config_.leveling_samples)
    {
      leveling_sum_ += sample.specific_force_mps2;
      if (++leveling_count_ < config_.leveling_samples)
        return true;
      // At rest the specific force is gravity's reaction, map's +z seen in body.
      const Eigen::Vector3d f = leveling_sum_ / leveling_count_;
      const double roll = std::atan2(f.y(), f.z());
      const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
      initial_state_.orientation = Eigen::AngleAxisd(initial_yaw_rad_, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
    }
    event.state = initial_state_;
    events_.push_back(event);
    start_t_s_ = sample.t_s;
    return true;
  }
  event.state = events_.back().state;
  events_.push_back(event);
  propagateTo(events_.size() - 2, sample.t_s, &events_.back().state);

  processPending();
  if (config_.use_zero_velocity && on_ground_ &&
      sample.t_s - last_zero_velocity_t_s_ >= config_.zero_velocity_period_s - 1e-9)
  {
    last_zero_velocity_t_s_ = sample.t_s;
    Event zero_velocity;
    zero_velocity.kind = Kind::kZeroVelocity;
    zero_velocity.t_s = sample.t_s;
    insert(zero_velocity);
  }
  prune();
  return true;
}

UpdateStatus StateEstimator::addVoPose(const PoseMeasurement& pose)
{
  if (!pose.position_m.allFinite() || !pose.orientation.coeffs().allFinite() ||
      pose.orientation.norm() < 0.5)
    return UpdateStatus::kIgnored;
  Event event;
  event.kind = Kind::kVoPose;
  event.t_s = pose.t_s;
  event.pose = pose;
  event.pose.orientation.normalize();
  return insert(event);
}

UpdateStatus StateEstimator::addLaserRange(double t_s, double range_m)
{
  if (!config_.use_laser || events_.empty() || !std::isfinite(range_m) ||
      range_m <= config_.laser_min_range_m || range_m >= config_.laser_max_range_m)
    return UpdateStatus::kIgnored;
  const double tilt_cosine = state().orientation.toRotationMatrix()(2, 2);
  if (tilt_cosine < std::cos(config_.laser_max_tilt_rad))
    return UpdateStatus::kIgnored;
  Event event;
  event.kind = Kind::kLaser;
  event.t_s = t_s;
  event.value = range_m;
  return insert(event);
}

UpdateStatus StateEstimator::addBaroHeight(double t_s, double height_above_takeoff_m)
{
  if (!config_.use_baro || !std::isfinite(height_above_takeoff_m))
    return UpdateStatus::kIgnored;
  Event event;
  event.kind = Kind::kBaro;
  event.t_s = t_s;
  event.value = height_above_takeoff_m;
  return insert(event);
}

UpdateStatus StateEstimator::addAttitude(double t_s, const Eigen::Quaterniond& orientation)
{
  if (!config_.use_attitude || !orientation.coeffs().allFinite() || orientation.norm() < 0.5)
    return UpdateStatus::kIgnored;
  Event event;
  event.kind = Kind::kAttitude;
  event.t_s = t_s;
  event.attitude = orientation.normalized();
  return insert(event);
}

UpdateStatus StateEstimator::addPositionFix(const PositionFix& fix)
{
  if (!config_.use_position_fix || !fix.position_m.allFinite() || !fix.covariance.allFinite())
    return UpdateStatus::kIgnored;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(
      0.5 * (fix.covariance + fix.covariance.transpose()));
  if (eigen.info() != Eigen::Success)
    return UpdateStatus::kIgnored;
  Event event;
  event.kind = Kind::kPositionFix;
  event.t_s = fix.t_s;
  const double max_variance = config_.position_fix_max_std_m * config_.position_fix_max_std_m;
  for (int i = 0; i < 3; ++i)
  {
    const double variance = eigen.eigenvalues()(i);
    if (!(variance > 0.0) || variance > max_variance)
      continue;
    const int k = event.fix_directions++;
    event.fix_basis.col(k) = eigen.eigenvectors().col(i);
    event.fix_observed_m(k) = eigen.eigenvectors().col(i).dot(fix.position_m);
    event.fix_std_m(k) = std::max(std::sqrt(variance), config_.position_fix_std_floor_m);
  }
  if (event.fix_directions == 0)
    return UpdateStatus::kIgnored;
  const double gap_s = fix.t_s - std::max(last_fix_accepted_t_s_, start_t_s_);
  if (gap_s > config_.position_fix_timeout_s)
  {
    const double walk = config_.ekf.vo_drift_random_walk_m_sqrt_s;
    event.drift_catch_up_m2 = walk * walk * std::min(gap_s, kMaxDriftCatchUpS);
  }
  return insert(event);
}

void StateEstimator::setOnGround(bool on_ground)
{
  on_ground_ = on_ground;
}

void StateEstimator::reportVoState(double t_s, bool lost)
{
  if (lost)
  {
    if (!vo_reported_lost_ && config_.vo_flicker_max_losses > 0)
    {
      // A new LOST episode: counted over the flicker window.
      while (!vo_loss_starts_s_.empty() &&
             vo_loss_starts_s_.front() < t_s - config_.vo_flicker_window_s)
        vo_loss_starts_s_.pop_front();
      if (static_cast<int>(vo_loss_starts_s_.size()) + 1 == config_.vo_flicker_max_losses)
        vo_flicker_since_s_ = t_s;
      vo_loss_starts_s_.push_back(t_s);
    }
    vo_lost_t_s_ = vo_reported_lost_ ? std::max(vo_lost_t_s_, t_s) : t_s;
    vo_reported_lost_ = true;
  }
  else if (vo_reported_lost_ && t_s > vo_lost_t_s_)
  {
    vo_reported_lost_ = false;
  }
}

UpdateStatus StateEstimator::insert(Event event)
{
  if (events_.empty())
    return UpdateStatus::kIgnored;
  if (event.t_s < events_.front().t_s)
  {
    ++countersOf(event.kind).rejected_too_old;
    return UpdateStatus::kRejectedTooOld;
  }
  if (event.t_s > events_.back().t_s)
  {
    const auto after =
        std::upper_bound(pending_.begin(), pending_.end(), event.t_s,
                         [](double t_s, const Event& pending) { return t_s < pending.t_s; });
    pending_.insert(after, event);
    if (pending_.size() > kMaxPending)
    {
      ++countersOf(pending_.front().kind).rejected_too_old;
      pending_.erase(pending_.begin());
    }
    return UpdateStatus::kPending;
  }

  // After every event at or before its stamp.
  std::size_t index = events_.size();
  while (events_[index - 1].t_s > event.t_s)
    --index;
  event.state = events_[index - 1].state;
  propagateTo(index - 1, event.t_s, &event.state);
  const UpdateStatus status = fuseNew(&event, &event.state);
  if (!event.accepted)
    return status;

  // Re-run what came after, the measurements accepted then without a new gate decision.
  events_.insert(events_.begin() + static_cast<std::ptrdiff_t>(index), event);
  for (std::size_t i = index + 1; i < events_.size(); ++i)
  {
    Event& later = events_[i];
    later.state = events_[i - 1].state;
    propagateTo(i - 1, later.t_s, &later.state);
    if (later.kind != Kind::kImu)
      applyMeasurement(later, false, &later.state);
  }
  return status;
}

UpdateStatus StateEstimator::fuseNew(Event* event, FilterState* state)
{
  const bool vo = event->kind == Kind::kVoPose;
  if (vo)
    event->noise_scale = vo_noise_inflation_;
  UpdateOutcome outcome = applyMeasurement(*event, true, state);
  if (vo && !outcome.accepted && config_.vo_fuse_without_height &&
      event->t_s - last_height_accepted_t_s_ <= config_.vo_height_sensor_window_s)
  {
    // The height sensors hold z: the pose's x, y and attitude may still agree.
    event->without_height = true;
    outcome = applyMeasurement(*event, true, state);
    if (outcome.accepted)
      ++counters_.vo_fused_without_height;
    else
      event->without_height = false;
  }
  MeasurementCounters& counters = countersOf(event->kind);
  if (outcome.accepted)
  {
    ++counters.accepted;
    event->accepted = true;
    if (event->kind == Kind::kPositionFix)
      last_fix_accepted_t_s_ = std::max(last_fix_accepted_t_s_, event->t_s);
    if (event->kind == Kind::kZeroVelocity)
      consecutive_zero_velocity_refusals_ = 0;
    if (event->kind == Kind::kLaser || event->kind == Kind::kBaro)
      last_height_accepted_t_s_ = std::max(last_height_accepted_t_s_, event->t_s);
    if (vo)
    {
      last_vo_accepted_t_s_ = std::max(last_vo_accepted_t_s_, event->t_s);
      consecutive_vo_rejections_ = 0;
      if (vo_reported_lost_ && event->t_s > vo_lost_t_s_)
        vo_reported_lost_ = false;
      if (event->without_height)
      {
        // The VO's height keeps disagreeing: after a run of them, the VO re-anchors on the
        // estimate (its x and y agree: they were just fused), once per run.
        if (config_.vo_request_reanchor && !vo_reanchor_pending_ &&
            config_.vo_reset_after_rejections > 0 &&
            ++consecutive_vo_height_refusals_ >= config_.vo_reset_after_rejections)
        {
          consecutive_vo_height_refusals_ = 0;
          vo_reanchor_pending_ = true;
          ++counters_.vo_reanchor_requests;
          event->reset_drift_after = true;
          resetVoDrift(state);
          return UpdateStatus::kReanchorRequested;
        }
        return UpdateStatus::kAccepted;
      }
      consecutive_vo_height_refusals_ = 0;
      vo_reanchor_pending_ = false;
      if (outcome.mahalanobis_squared < 6.0)
        vo_noise_inflation_ = std::max(1.0, vo_noise_inflation_ * config_.vo_noise_inflation_decay);
    }
    return UpdateStatus::kAccepted;
  }
  ++counters.rejected_gate;
  if (event->kind == Kind::kZeroVelocity)
  {
    if (config_.zero_velocity_reset_after_rejections <= 0 ||
        ++consecutive_zero_velocity_refusals_ < config_.zero_velocity_reset_after_rejections)
      return UpdateStatus::kRejectedGate;
    consecutive_zero_velocity_refusals_ = 0;
    event->kind = Kind::kZeroVelocityReset;
    applyMeasurement(*event, false, state);
    event->accepted = true;
    ++counters_.zero_velocity_resets;
    return UpdateStatus::kReset;
  }
  if (!vo || vo_reported_lost_)
    return UpdateStatus::kRejectedGate;
  ++consecutive_vo_rejections_;
  if (config_.vo_reset_after_rejections <= 0 ||
      consecutive_vo_rejections_ < config_.vo_reset_after_rejections)
    return UpdateStatus::kRejectedGate;
  if (config_.vo_request_reanchor && !vo_reanchor_pending_)
  {
    vo_reanchor_pending_ = true;
    consecutive_vo_rejections_ = 0;
    ++counters_.vo_reanchor_requests;
    // The VO re-anchors on p (the node publishes the request with /state/odometry): from here
    // on it reports p without the drift the filter had estimated.
    event->kind = Kind::kVoDriftReset;
    applyMeasurement(*event, false, state);
    event->accepted = true;
    return UpdateStatus::kReanchorRequested;
  }
  vo_reanchor_pending_ = false;
  // A VO that reports OK and consistently disagrees: trust it rather than lock it out, and
  // weigh it less until it agrees again.
  vo_noise_inflation_ = std::min(config_.vo_max_noise_inflation,
                                 vo_noise_inflation_ * config_.vo_reset_covariance_scale);
  event->noise_scale = vo_noise_inflation_;
  event->kind = Kind::kVoReset;
  applyMeasurement(*event, false, state);
  event->accepted = true;
  ++counters_.vo_resets;
  consecutive_vo_rejections_ = 0;
  last_vo_accepted_t_s_ = std::max(last_vo_accepted_t_s_, event->t_s);
  return UpdateStatus::kReset;
}

UpdateOutcome StateEstimator::applyMeasurement(const Event& event, bool gated,
                                               FilterState* state) const
{
  const Config& c = config_;
  const auto gate = [gated](double threshold) { return gated ? threshold : 0.0; };
  switch (event.kind)
  {
    case Kind::kVoPose:
    {
      const LinearizedMeasurement<6> pose =
          poseMeasurement(*state, event.pose.position_m, event.pose.orientation,
                          event.noise_scale * voNoise(event.pose.covariance));
      if (!event.without_height)
        return ekf_.update(pose, gate(vo_gate_), state);
      const UpdateOutcome outcome =
          ekf_.update(withoutHeight(pose), gate(vo_without_height_gate_), state);
      if (event.reset_drift_after)
        resetVoDrift(state);  // the re-anchor it asked for (replays too)
      return outcome;
    }
    case Kind::kVoReset:
      resetPose(event.pose.position_m, event.pose.orientation,
                event.noise_scale * voNoise(event.pose.covariance), state);
      return UpdateOutcome{true, 0.0};
    case Kind::kLaser:
      return ekf_.update(laserRangeMeasurement(*state, event.value, c.floor_z_m, c.laser_offset_m,
                                               c.laser_noise_m),
                         gate(laser_gate_), state);
    case Kind::kBaro:
      return ekf_.update(baroHeightMeasurement(*state, event.value, c.takeoff_z_m, c.baro_noise_m),
                         gate(baro_gate_), state);
    case Kind::kZeroVelocity:
      return ekf_.update(zeroVelocityMeasurement(*state, c.zero_velocity_std_mps),
                         gate(zero_velocity_gate_), state);
    case Kind::kAttitude:
      return ekf_.update(tiltMeasurement(*state, event.attitude, c.attitude_tilt_std_rad),
                         gate(attitude_gate_), state);
    case Kind::kPositionFix:
    {
      if (event.drift_catch_up_m2 > 0.0)
        state->covariance.block<3, 3>(I::kVoDrift, I::kVoDrift) +=
            event.drift_catch_up_m2 * Eigen::Matrix3d::Identity();
      const double threshold = gate(position_fix_gates_[event.fix_directions - 1]);
      switch (event.fix_directions)
      {
        case 1:
          return ekf_.update(
              positionFixMeasurement<1>(*state, event.fix_basis.leftCols<1>(),
                                        event.fix_observed_m.head<1>(), event.fix_std_m.head<1>()),
              threshold, state);
        case 2:
          return ekf_.update(
              positionFixMeasurement<2>(*state, event.fix_basis.leftCols<2>(),
                                        event.fix_observed_m.head<2>(), event.fix_std_m.head<2>()),
              threshold, state);
        default:
          return ekf_.update(positionFixMeasurement<3>(*state, event.fix_basis,
                                                       event.fix_observed_m, event.fix_std_m),
                             threshold, state);
      }
    }
    case Kind::kVoDriftReset:
      resetVoDrift(state);
      return UpdateOutcome{true, 0.0};
    case Kind::kZeroVelocityReset:
      resetVelocity(c.zero_velocity_std_mps, c.initial_accel_bias_std_mps2, state);
      return UpdateOutcome{true, 0.0};
    case Kind::kImu:
      break;
  }
  return UpdateOutcome{};
}

void StateEstimator::propagateTo(std::size_t previous_index, double t_s, FilterState* state) const
{
  const double t0_s = events_[previous_index].t_s;
  if (!(t_s > t0_s))
    return;
  // The IMU samples around the interval; the front event is always one.
  std::size_t before = previous_index;
  while (events_[before].kind != Kind::kImu)
    --before;
  const ImuSample& first = events_[before].imu;
  const ImuSample* next = nullptr;
  for (std::size_t i = previous_index + 1; i < events_.size(); ++i)
  {
    if (events_[i].kind == Kind::kImu)
    {
      next = &events_[i].imu;
      break;
    }
  }
  // Mid-interval sample (trapezoidal in the rates): the IMU samples are instantaneous values.
  const ImuSample mid = next ? interpolate(first, *next, 0.5 * (t0_s + t_s)) : first;
  // A fix stamped later than t_s (a replay) also counts: the drift was observed around then.
  const bool grow_drift = t_s - last_fix_accepted_t_s_ <= config_.position_fix_timeout_s;
  ekf_.propagate(mid.angular_velocity_rad_s, mid.specific_force_mps2, t_s - t0_s, state,
                 grow_drift);
}

void StateEstimator::processPending()
{
  while (!pending_.empty() && pending_.front().t_s <= events_.back().t_s)
  {
    const Event event = pending_.front();
    pending_.erase(pending_.begin());
    insert(event);
  }
}

void StateEstimator::prune()
{
  const double horizon_s = events_.back().t_s - config_.buffer_duration_s;
  while (events_.size() > 1 && events_[1].t_s <= horizon_s)
    events_.pop_front();
  while (events_.size() > 1 && events_.front().kind != Kind::kImu)
    events_.pop_front();
}

MeasurementCounters& StateEstimator::countersOf(Kind kind)
{
  switch (kind)
  {
    case Kind::kLaser:
      return counters_.laser;
    case Kind::kBaro:
      return counters_.baro;
    case Kind::kZeroVelocity:
    case Kind::kZeroVelocityReset:
      return counters_.zero_velocity;
    case Kind::kAttitude:
      return counters_.attitude;
    case Kind::kPositionFix:
      return counters_.position_fix;
    default:
      return counters_.vo;
  }
}

Matrix6d StateEstimator::voNoise(const Matrix6d& covariance) const
{
  Matrix6d R =
      covariance.allFinite()
          ? Matrix6d(config_.vo_covariance_scale * 0.5 * (covariance + covariance.transpose()))
          : Matrix6d::Zero();
  for (int i = 0; i < 6; ++i)
  {
    const double floor =
        i < 3 ? config_.vo_position_std_floor_m : config_.vo_rotation_std_floor_rad;
    R(i, i) = std::max(R(i, i), floor * floor);
  }
  return R;
}

const FilterState& StateEstimator::state() const
{
  return events_.empty() ? initial_state_ : events_.back().state;
}

double StateEstimator::time_s() const
{
  return events_.empty() ? 0.0 : events_.back().t_s;
}

Eigen::Vector3d StateEstimator::angularVelocity() const
{
  for (auto it = events_.rbegin(); it != events_.rend(); ++it)
  {
    if (it->kind == Kind::kImu)
      return it->imu.angular_velocity_rad_s - events_.back().state.gyro_bias_rad_s;
  }
  return Eigen::Vector3d::Zero();
}

double StateEstimator::voAge(double now_s) const
{
  return now_s - (last_vo_accepted_t_s_ > kNever ? last_vo_accepted_t_s_ : start_t_s_);
}

Health StateEstimator::health(double now_s) const
{
  if (events_.empty() || now_s - time_s() > config_.imu_timeout_s)
    return Health::kLost;
  const double age_s = voAge(now_s);
  if (age_s > config_.lost_timeout_s)
    return Health::kLost;
  const double flicker_s = voFlickerDuration(now_s);
  if (flicker_s > config_.lost_timeout_s)
    return Health::kLost;
  // Before the first VO pose the estimate is the IMU's and the heights' alone: not OK, so
  // that the controller refuses the take-off until the VO is up (a mission took off 0.05 s
  // after the estimator started, the camera's first pair came 1.2 s later, 1 m up).
  if (last_vo_accepted_t_s_ <= kNever)
    return Health::kDegraded;
  // A LOST frame or two (a blur, a bland view) are bridged by the IMU: only a VO silent for
  // vo_timeout_s, or one that keeps losing its track, degrades the health.
  if (age_s > config_.vo_timeout_s || flicker_s >= 0.0)
    return Health::kDegraded;
  return Health::kOk;
}

int StateEstimator::voLossesInWindow(double now_s) const
{
  return static_cast<int>(std::count_if(
      vo_loss_starts_s_.begin(), vo_loss_starts_s_.end(),
      [&](double t_s) { return t_s >= now_s - config_.vo_flicker_window_s && t_s <= now_s; }));
}

double StateEstimator::voFlickerDuration(double now_s) const
{
  if (config_.vo_flicker_max_losses <= 0 || voLossesInWindow(now_s) < config_.vo_flicker_max_losses)
    return -1.0;
  return now_s - vo_flicker_since_s_;
}

std::string StateEstimator::healthReason(double now_s) const
{
  if (events_.empty())
    return started_ ? "no IMU sample yet" : "not initialised";
  char reason[160];
  if (now_s - time_s() > config_.imu_timeout_s)
  {
    std::snprintf(reason, sizeof(reason), "no IMU sample for %.2f s (imu_timeout_s %.2f)",
                  now_s - time_s(), config_.imu_timeout_s);
    return reason;
  }
  const double age_s = voAge(now_s);
  const char* what =
      last_vo_accepted_t_s_ > kNever ? "no VO pose accepted for" : "no VO pose yet, for";
  if (age_s > config_.lost_timeout_s)
  {
    std::snprintf(reason, sizeof(reason), "%s %.2f s (lost_timeout_s %.2f)", what, age_s,
                  config_.lost_timeout_s);
    return reason;
  }
  const double flicker_s = voFlickerDuration(now_s);
  if (flicker_s >= 0.0)
  {
    std::snprintf(reason, sizeof(reason),
                  "the VO lost its track %d times in %.1f s (vo_flicker_max_losses %d), for %.2f "
                  "s%s",
                  voLossesInWindow(now_s), config_.vo_flicker_window_s,
                  config_.vo_flicker_max_losses, flicker_s,
                  flicker_s > config_.lost_timeout_s ? " (lost_timeout_s)" : "");
    return reason;
  }
  if (age_s > config_.vo_timeout_s || last_vo_accepted_t_s_ <= kNever)
  {
    std::snprintf(reason, sizeof(reason), "%s %.2f s (vo_timeout_s %.2f)%s", what, age_s,
                  config_.vo_timeout_s, vo_reported_lost_ ? ", the VO reports LOST" : "");
    return reason;
  }
  return "";
}

std::string validate(const StateEstimator::Config& c)
{
  sim::ConfigCheck check;
  const auto probability = [&check](const char* name, double value)
  {
    check.require(std::isfinite(value) && value > 0.0 && value < 1.0,
                  std::string(name) + " must be in (0, 1) (got " + std::to_string(value) + ")");
  };
  check.nested("ekf", validate(c.ekf))
      .positive("initial_position_std_m", c.initial_position_std_m)
      .positive("initial_velocity_std_mps", c.initial_velocity_std_mps)
      .positive("initial_tilt_std_rad", c.initial_tilt_std_rad)
      .positive("initial_yaw_std_rad", c.initial_yaw_std_rad)
      .positive("initial_accel_bias_std_mps2", c.initial_accel_bias_std_mps2)
      .positive("initial_gyro_bias_std_rad_s", c.initial_gyro_bias_std_rad_s)
      .inRange("leveling_samples", c.leveling_samples, 0, 10000)
      .inRange("buffer_duration_s", c.buffer_duration_s, 0.05, 10.0)
      .positive("vo_covariance_scale", c.vo_covariance_scale)
      .positive("vo_position_std_floor_m", c.vo_position_std_floor_m)
      .positive("vo_rotation_std_floor_rad", c.vo_rotation_std_floor_rad)
      .inRange("vo_reset_after_rejections", c.vo_reset_after_rejections, 0, 1000)
      .inRange("vo_reset_covariance_scale", c.vo_reset_covariance_scale, 1.0, 1e3)
      .inRange("vo_noise_inflation_decay", c.vo_noise_inflation_decay, 0.0, 1.0)
      .inRange("vo_max_noise_inflation", c.vo_max_noise_inflation, 1.0, 1e6)
      .positive("vo_timeout_s", c.vo_timeout_s)
      .positive("lost_timeout_s", c.lost_timeout_s)
      .require(c.lost_timeout_s > c.vo_timeout_s, "lost_timeout_s must exceed vo_timeout_s")
      .positive("imu_timeout_s", c.imu_timeout_s)
      .positive("laser_noise_m", c.laser_noise_m)
      .nonNegative("laser_min_range_m", c.laser_min_range_m)
      .positive("laser_max_range_m", c.laser_max_range_m)
      .require(c.laser_max_range_m > c.laser_min_range_m,
               "laser_max_range_m must exceed laser_min_range_m")
      .finite("laser_offset_m", c.laser_offset_m)
      .inRange("laser_max_tilt_rad", c.laser_max_tilt_rad, 0.0, 1.4)
      .finite("floor_z_m", c.floor_z_m)
      .positive("baro_noise_m", c.baro_noise_m)
      .finite("takeoff_z_m", c.takeoff_z_m)
      .positive("zero_velocity_std_mps", c.zero_velocity_std_mps)
      .positive("zero_velocity_period_s", c.zero_velocity_period_s)
      .inRange("vo_flicker_max_losses", c.vo_flicker_max_losses, 0, 1000)
      .positive("vo_flicker_window_s", c.vo_flicker_window_s)
      .inRange("zero_velocity_reset_after_rejections", c.zero_velocity_reset_after_rejections, 0,
               1000)
      .positive("attitude_tilt_std_rad", c.attitude_tilt_std_rad)
      .positive("position_fix_max_std_m", c.position_fix_max_std_m)
      .positive("position_fix_std_floor_m", c.position_fix_std_floor_m)
      .positive("position_fix_timeout_s", c.position_fix_timeout_s)
      .positive("vo_height_sensor_window_s", c.vo_height_sensor_window_s);
  probability("vo_gate_probability", c.vo_gate_probability);
  probability("laser_gate_probability", c.laser_gate_probability);
  probability("baro_gate_probability", c.baro_gate_probability);
  probability("zero_velocity_gate_probability", c.zero_velocity_gate_probability);
  probability("attitude_gate_probability", c.attitude_gate_probability);
  probability("position_fix_gate_probability", c.position_fix_gate_probability);
  return check.error();
}

}  // namespace estimation
}  // namespace surface_teleop
