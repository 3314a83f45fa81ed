#include "surface_teleop/control/surface_controller.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace surface_teleop
{
namespace control
{
namespace
{
// Bounds on the step used to integrate references: a late or repeated odometry message must
// not make the approach reference or the yaw reference jump.
constexpr double kMaxStepS = 0.1;
// The back-away hands over to the autopilot at the latest this long after its profile ends.
constexpr double kBackAwayMarginS = 10.0;
// A measured attitude tilted beyond this (the M100's 35 deg limit and a margin) is not used by
// the disturbance observer: a flip or a bad pose, not a thrust direction.
constexpr double kMaxMeasuredTiltRad = 60.0 * M_PI / 180.0;

std::string prefixed(const std::string& part, const std::string& reason)
{
  return reason.empty() ? reason : part + "." + reason;
}

// The config, or std::invalid_argument naming its first bad field.
const ControllerConfig& checked(const ControllerConfig& config)
{
  const std::string reason = validate(config);
  if (!reason.empty())
    throw std::invalid_argument("invalid controller config: " + reason);
  return config;
}

}  // namespace

std::string toString(MissionState state)
{
  switch (state)
  {
    case MissionState::kIdle:
      return "IDLE";
    case MissionState::kTakingOff:
      return "TAKING_OFF";
    case MissionState::kHold:
      return "HOLD";
    case MissionState::kApproach:
      return "APPROACH";
    case MissionState::kTeleop:
      return "TELEOP";
    case MissionState::kLanding:
      return "LANDING";
  }
  return "UNKNOWN";
}

std::string toString(LandingPhase phase)
{
  switch (phase)
  {
    case LandingPhase::kNone:
      return "NONE";
    case LandingPhase::kBackAway:
      return "BACK_AWAY";
    case LandingPhase::kHandover:
      return "HANDOVER";
    case LandingPhase::kAutopilot:
      return "AUTOPILOT";
  }
  return "UNKNOWN";
}

std::string validate(const MissionConfig& c)
{
  std::ostringstream out;
  if (!(c.approach_speed_mps > 0.0) || !(c.approach_speed_mps <= 2.0))
    out << "approach_speed_mps must be in (0, 2] (got " << c.approach_speed_mps << ")";
  else if (!(c.approach_deceleration_mps2 > 0.0) || !(c.approach_deceleration_mps2 <= 5.0))
    out << "approach_deceleration_mps2 must be in (0, 5] (got " << c.approach_deceleration_mps2
        << ")";
  else if (!(c.approach_lookahead_s >= 0.0) || !(c.approach_lookahead_s <= 2.0))
    out << "approach_lookahead_s must be in [0, 2] (got " << c.approach_lookahead_s << ")";
  else if (!(c.capture_distance_m > 0.0) || !std::isfinite(c.capture_distance_m))
    out << "capture_distance_m must be positive (got " << c.capture_distance_m << ")";
  else if (!(c.zero_input_hold_delay_s >= 0.0) || !std::isfinite(c.zero_input_hold_delay_s))
    out << "zero_input_hold_delay_s must be >= 0 (got " << c.zero_input_hold_delay_s << ")";
  else if (!(c.hold_capture_speed_mps > 0.0) || !std::isfinite(c.hold_capture_speed_mps))
    out << "hold_capture_speed_mps must be positive (got " << c.hold_capture_speed_mps << ")";
  else if (c.hold_capture_speed_mps > kM100MaxDescentSpeedMps)
    out << "hold_capture_speed_mps must be at most " << kM100MaxDescentSpeedMps
        << " m/s, the M100's descent speed (got " << c.hold_capture_speed_mps << ")";
  else if (!(c.takeoff_timeout_s > 0.0) || !std::isfinite(c.takeoff_timeout_s))
    out << "takeoff_timeout_s must be positive (got " << c.takeoff_timeout_s << ")";
  else if (!(c.landing_clearance_m >= 0.0) || !(c.landing_clearance_m <= 5.0))
    out << "landing_clearance_m must be in [0, 5] m (got " << c.landing_clearance_m << ")";
  else if (!(c.landing_max_back_away_m >= c.landing_clearance_m) ||
           !(c.landing_max_back_away_m <= 10.0))
    out << "landing_max_back_away_m must be in [landing_clearance_m, 10] m (got "
        << c.landing_max_back_away_m << ")";
  return out.str();
}

std::string validate(const ControllerConfig& c)
{
  for (const std::string& reason :
       {prefixed("input", validate(c.input)), prefixed("filter", validate(c.filter)),
        prefixed("feedback", validate(c.feedback)), prefixed("yaw", validate(c.yaw)),
        prefixed("guard", validate(c.guard)), prefixed("mission", validate(c.mission)),
        prefixed("disturbance", validate(c.disturbance)),
        prefixed("failsafe", validate(c.failsafe)), prefixed("prediction", validate(c.prediction))})
  {
    if (!reason.empty())
      return reason;
  }
  if (!(c.anticipation.tunnel_junction_radius_m >= 0.0) ||
      !(c.anticipation.tunnel_junction_radius_m <= 1.0))
    return "anticipation.tunnel_junction_radius_m must be in [0, 1] m (got " +
           std::to_string(c.anticipation.tunnel_junction_radius_m) + ")";
  if (!(c.anticipation.anticipation_s >= 0.0) || !(c.anticipation.anticipation_s <= 2.0))
    return "anticipation.lookahead_s must be in [0, 2] s (got " +
           std::to_string(c.anticipation.anticipation_s) + ")";
  if (!(c.odometry_timeout_s > 0.0) || !(c.odometry_timeout_s <= 5.0))
    return "odometry_timeout_s must be in (0, 5] s (got " + std::to_string(c.odometry_timeout_s) +
           ")";
  if (!(c.failsafe.odometry_lost_land_s > c.odometry_timeout_s))
    return "failsafe.odometry_lost_land_s must exceed odometry_timeout_s";
  if (!(c.anticipation.tunnel_switch_hysteresis_m >= 0.0) ||
      !(c.anticipation.tunnel_switch_hysteresis_m <= 1.0))
    return "anticipation.tunnel_switch_hysteresis_m must be in [0, 1] m (got " +
           std::to_string(c.anticipation.tunnel_switch_hysteresis_m) + ")";
  if (std::abs(c.filter.max_speed_mps - c.input.max_speed_mps) > 1e-9)
    return "filter.max_speed_mps must equal input.max_speed_mps (v_max of eqs. 9 and 14)";
  return "";
}

SurfaceController::SurfaceController(const ControllerConfig& config)
  : config_(checked(config)),
    guard_(config.guard),
    failsafe_(config.failsafe),
    yaw_(config.yaw),
    disturbance_(config.disturbance),
    predictor_(config.prediction)
{
}

void SurfaceController::setTransitionCallback(TransitionCallback callback)
{
  on_transition_ = std::move(callback);
}

void SurfaceController::transition(MissionState to, const std::string& why)
{
  if (to == state_)
    return;
  const MissionState from = state_;
  state_ = to;
  if (on_transition_)
    on_transition_(from, to, why);
}

void SurfaceController::enterHold(const Eigen::Vector3d& point, bool on_surface,
                                  const std::string& why)
{
  hold_point_ = point;
  hold_on_surface_ = on_surface;
  zero_input_since_s_ = -1.0;
  transition(MissionState::kHold, why);
}

bool SurfaceController::setSurface(const SurfaceSpec& spec, std::string* reason)
{
  const std::string why = validate(spec);
  if (!why.empty())
  {
    if (reason)
      *reason = "refused " + toString(spec.type) + ": " + why + "; the surface in use is kept";
    return false;
  }
  try
  {
    surface_ = makeSurface(spec, config_.anticipation);
  }
  catch (const std::invalid_argument& e)
  {
    if (reason)
      *reason = "refused " + toString(spec.type) + ": " + e.what() + "; the surface in use is kept";
    return false;
  }
  subplane_ = -1;
  if (state_ == MissionState::kTeleop || state_ == MissionState::kApproach ||
      (state_ == MissionState::kHold && hold_on_surface_))
  {
    // Never jump onto the new surface: hold where the MAV is; engage flies it there.
    hold_requested_ = true;
    enterHold(has_state_ ? last_state_.position : hold_point_, false,
              "surface changed: engage to fly onto the new " + toString(spec.type));
  }
  if (reason)
    *reason = "surface set: " + toString(spec.type);
  return true;
}

bool SurfaceController::canTakeoff(std::string* reason) const
{
  std::string why;
  if (state_ != MissionState::kIdle)
    why = "take-off needs IDLE (state is " + toString(state_) + ")";
  else if (localization_ != LocalizationHealth::kOk)
    why = "take-off needs the localization OK (it is " + toString(localization_) + ": " +
          localization_reason_ + ")";
  else if (failsafe_.status().battery_critical)
    why = "take-off needs the battery above failsafe/battery_land_percent (" +
          failsafe_.status().reason + ")";
  if (reason && !why.empty())
    *reason = why;
  return why.empty();
}

void SurfaceController::takeoffStarted(double received_s)
{
  takeoff_start_s_ = controlTime(received_s);
  ground_z_m_ = has_state_ ? last_state_.position.z() : 0.0;
  transition(MissionState::kTakingOff, "autopilot take-off task accepted");
}

bool SurfaceController::requestEngage(std::string* reason)
{
  std::string why;
  if (!surface_)
    why = "no surface set";
  else if (!has_state_)
    why = "no vehicle state yet";
  else if (state_ != MissionState::kHold && state_ != MissionState::kTeleop &&
           state_ != MissionState::kApproach)
    why = "engage needs the MAV in the air (state is " + toString(state_) + ")";
  else if (localization_ != LocalizationHealth::kOk)
    why = "engage needs the localization OK (it is " + toString(localization_) + ": " +
          localization_reason_ + ")";
  if (!why.empty())
  {
    if (reason)
      *reason = why;
    return false;
  }
  hold_requested_ = false;
  suspended_approach_ = false;
  if (state_ == MissionState::kHold && !hold_on_surface_)
  {
    approach_reference_ = hold_point_;  // the reference starts where it is: no jump
    approach_speed_ = 0.0;
    approach_target_ = surface_->project(last_state_.position, subplane_).xi_des;
    transition(MissionState::kApproach, "engage: flying onto the " + toString(surface_->type()));
  }
  if (reason)
    *reason = "engaged (" + toString(state_) + ")";
  return true;
}

bool SurfaceController::requestHold(std::string* reason)
{
  std::string why;
  switch (state_)
  {
    case MissionState::kTeleop:
      hold_requested_ = true;
      enterHold(surface_->project(last_state_.position, subplane_).xi_des, true, "hold requested");
      break;
    case MissionState::kApproach:
      hold_requested_ = true;
      enterHold(approach_reference_, false, "hold requested during approach");
      break;
    case MissionState::kHold:
      hold_requested_ = true;
      suspended_approach_ = false;
      break;
    default:
      why = "hold needs the MAV in the air (state is " + toString(state_) + ")";
  }
  if (reason)
    *reason = why.empty() ? "holding" : why;
  return why.empty();
}

bool SurfaceController::canLand(std::string* reason) const
{
  if (state_ == MissionState::kIdle || state_ == MissionState::kLanding)
  {
    if (reason)
      *reason = "landing needs the MAV in the air (state is " + toString(state_) + ")";
    return false;
  }
  return true;
}

bool SurfaceController::requestLanding(const std::string& why, std::string* reason)
{
  if (!canLand(reason))
    return false;
  beginLanding(why, true);
  if (reason)
    *reason = landing_phase_ == LandingPhase::kBackAway ? "landing: backing away first" : "landing";
  return true;
}

void SurfaceController::beginLanding(const std::string& why, bool back_away)
{
  suspended_approach_ = false;
  odometry_hold_ = false;
  const bool flown = state_ == MissionState::kHold || state_ == MissionState::kApproach ||
                     state_ == MissionState::kTeleop;
  landing_blind_ = !back_away || !has_state_;
  landing_phase_ = LandingPhase::kHandover;
  double distance = 0.0;
  if (flown && back_away && has_state_ && surface_ && config_.mission.landing_clearance_m > 0.0)
  {
    // The back-away b along the outward normal n: the descent that follows is vertical, so
    // its lowest point (at the take-off height, h below) is n_z * h further behind than its
    // top when the surface faces upwards. In front by the clearance c at both ends:
    //   s0 + b >= c  and  s0 + b - n_z (h + b n_z) >= c,  s0 the MAV's distance in front.
    const Eigen::Vector3d p = last_state_.position;
    const Projection projection = surface_->project(p, subplane_);
    const Eigen::Vector3d n = projection.frame.e1;
    const double c = config_.mission.landing_clearance_m;
    const double s0 = n.dot(p - projection.xi_des);
    const double n_z = std::max(n.z(), 0.0);
    const double h = std::max(p.z() - ground_z_m_, 0.0);
    double b = c - s0;
    if (n_z > 0.0)
      b = n_z < 1.0 ? std::max(b, (c - s0 + n_z * h) / (1.0 - n_z * n_z))
                    : std::numeric_limits<double>::infinity();
    distance = std::min(std::max(b, 0.0), config_.mission.landing_max_back_away_m);
    if (distance > 0.0)
    {
      approach_reference_ = state_ == MissionState::kApproach ? approach_reference_
                            : state_ == MissionState::kHold   ? hold_point_
                                                              : projection.xi_des;
      approach_target_ = p + distance * n;
      approach_speed_ = 0.0;
      landing_phase_ = LandingPhase::kBackAway;
      // A MAV held off its back-away point (wind, a wall) is landed anyway, a bit later.
      back_away_deadline_s_ =
          now_s_ + distance / config_.mission.approach_speed_mps + kBackAwayMarginS;
    }
  }
  std::ostringstream text;
  text << why;
  if (landing_phase_ == LandingPhase::kBackAway)
    text << "; backing away " << distance << " m from the surface first";
  else if (landing_blind_)
    text << "; the autopilot lands where it is (no pose to back away on)";
  // Already landing (the operator's or a failsafe's): the landing in progress goes on.
  if (state_ != MissionState::kLanding)
    transition(MissionState::kLanding, text.str());
}

void SurfaceController::landingStarted()
{
  suspended_approach_ = false;
  landing_phase_ = LandingPhase::kAutopilot;
  transition(MissionState::kLanding, "autopilot landing task accepted");
}

void SurfaceController::onFlightStatus(FlightStatus status, double received_s)
{
  now_s_ = std::max(now_s_, controlTime(received_s));
  if (state_ == MissionState::kTakingOff && status == FlightStatus::kInAirStandby)
    pending_capture_hold_ = true;  // hold where the take-off ended, at the next state
  else if (state_ == MissionState::kLanding && status == FlightStatus::kOnGroundStandby)
  {
    landing_phase_ = LandingPhase::kNone;
    transition(MissionState::kIdle, "landed");
    applyFailsafes(now_s_, has_state_, 0.0);  // on the ground: the landing's latch is released
  }
}

void SurfaceController::onBattery(double percent)
{
  failsafe_.onBattery(percent);
}

void SurfaceController::onGroundStationLink(bool ok, const std::string& reason)
{
  ground_link_ok_ = ok;
  ground_link_reason_ = ok ? "" : reason;
}

const FailsafeStatus& SurfaceController::checkFailsafes(double received_s)
{
  const double now = controlTime(received_s);
  const double age = has_state_ ? now - last_state_.stamp_s : 0.0;
  return applyFailsafes(now, has_state_ && age <= config_.odometry_timeout_s, age);
}

const FailsafeStatus& SurfaceController::applyFailsafes(double now_s, bool odometry_ok,
                                                        double odometry_age_s)
{
  FailsafeInputs in;
  in.now_s = now_s;
  in.in_air = state_ != MissionState::kIdle;
  in.operator_flown = state_ == MissionState::kHold || state_ == MissionState::kApproach ||
                      state_ == MissionState::kTeleop;
  const bool commands_ok = guard_.linkOk(now_s);
  in.link_ok = commands_ok && ground_link_ok_;
  in.link_reason = !ground_link_ok_ ? "ground station: " + ground_link_reason_
                   : !commands_ok   ? "no valid command within guard/timeout_s"
                                    : "";
  in.odometry_ok = odometry_ok;
  in.odometry_age_s = odometry_age_s;
  in.localization = localization_;
  in.localization_reason = localization_reason_;
  const FailsafeStatus& status = failsafe_.update(in);

  if (status.action == FailsafeAction::kLand && !status.land_may_back_away &&
      state_ == MissionState::kLanding && landing_phase_ != LandingPhase::kAutopilot)
  {
    // A landing that backs away on a pose it no longer has: the autopilot lands it now.
    landing_phase_ = LandingPhase::kHandover;
    landing_blind_ = true;
  }
  else if (status.action == FailsafeAction::kLand &&
           (in.operator_flown || state_ == MissionState::kTakingOff))
    beginLanding("failsafe: " + status.land_reason,
                 status.land_may_back_away && state_ != MissionState::kTakingOff);
  else if (!odometry_ok && has_state_ &&
           (state_ == MissionState::kTeleop || state_ == MissionState::kApproach))
  {
    // Nothing to control: the node sends no setpoint, the autopilot levels the MAV on its IMU.
    const std::string why = "no odometry for " + std::to_string(odometry_age_s).substr(0, 4) +
                            " s; tele-operation suspended";
    odometry_hold_ = true;
    if (state_ == MissionState::kTeleop)
      enterHold(surface_->project(last_state_.position, subplane_).xi_des, true, why);
    else
    {
      suspended_approach_ = true;
      enterHold(approach_reference_, false, why + " (approach)");
    }
  }
  return status;
}

void SurfaceController::onLocalizationHealth(LocalizationHealth health, const std::string& reason)
{
  const LocalizationHealth before = localization_;
  localization_ = health;
  localization_reason_ = reason;
  if (health == before)
    return;
  const std::string why =
      "localization " + toString(health) + (reason.empty() ? "" : ": " + reason);
  if (health != LocalizationHealth::kOk)
  {
    if (state_ == MissionState::kTeleop)
      enterHold(surface_->project(last_state_.position, subplane_).xi_des, true,
                why + "; tele-operation suspended");
    else if (state_ == MissionState::kApproach)
    {
      suspended_approach_ = true;
      enterHold(approach_reference_, false, why + "; approach suspended");
    }
    applyFailsafes(now_s_, has_state_, 0.0);  // LOST lands at once
    return;
  }
  if (state_ == MissionState::kHold && suspended_approach_ && !hold_requested_)
  {
    suspended_approach_ = false;
    approach_reference_ = hold_point_;
    approach_speed_ = 0.0;
    transition(MissionState::kApproach, why + "; approach resumed");
  }
  applyFailsafes(now_s_, has_state_, 0.0);  // LOST lands at once
}

bool SurfaceController::landingWanted() const
{
  return state_ == MissionState::kLanding && landing_phase_ == LandingPhase::kHandover;
}

bool SurfaceController::onOperatorCommand(const OperatorCommand& command, double received_s,
                                          std::string* reason)
{
  return guard_.accept(command, controlTime(received_s), reason);
}

bool SurfaceController::flyReference(double dt, ControlOutput* out, Eigen::Vector3d* a_ff)
{
  // Trapezoidal speed profile: accelerate, cruise, then brake so as to stop on the
  // target. The profile's acceleration is fed forward, taken approach_lookahead_s ahead:
  // without it the MAV, which answers an attitude command a few tenths of a second late,
  // lags the braking reference and overshoots the surface towards the structure.
  const Eigen::Vector3d to_target = approach_target_ - approach_reference_;
  const double remaining = to_target.norm();
  const double a_max = config_.mission.approach_deceleration_mps2;
  const double speed = std::min({config_.mission.approach_speed_mps, approach_speed_ + a_max * dt,
                                 std::sqrt(2.0 * a_max * remaining)});
  if (remaining > speed * dt && remaining > 1e-6 && dt > 0.0)
  {
    const Eigen::Vector3d direction = to_target / remaining;
    approach_reference_ += speed * dt * direction;
    out->v_des = speed * direction;
    const double lookahead = config_.mission.approach_lookahead_s;
    double a_ref = (speed - approach_speed_) / dt;
    if (lookahead > 0.0)
    {
      const double ahead = std::max(remaining - speed * lookahead, 0.0);
      const double speed_ahead =
          std::min(config_.mission.approach_speed_mps, std::sqrt(2.0 * a_max * ahead));
      a_ref = std::min(a_ref, std::max((speed_ahead - speed) / lookahead, -a_max));
    }
    *a_ff = a_ref * direction;
    approach_speed_ = speed;
  }
  else if (remaining <= speed * dt || remaining <= 1e-6)
  {
    approach_reference_ = approach_target_;
    approach_speed_ = 0.0;
  }
  out->xi_des = approach_reference_;
  return approach_reference_ == approach_target_;
}

ControlOutput SurfaceController::update(const VehicleState& state, double dt_s)
{
  const double dt = std::min(std::max(dt_s, 0.0), kMaxStepS);
  now_s_ = state.stamp_s;
  clock_offset_s_ = state.received_s > 0.0 ? state.received_s - state.stamp_s : 0.0;
  last_state_ = state;
  has_state_ = true;
  if (odometry_hold_)
  {
    // Back after an odometry loss: hold where the MAV is now (the autopilot let it drift),
    // not where it was; a suspended approach resumes from there.
    odometry_hold_ = false;
    if (state_ == MissionState::kHold)
      hold_point_ = hold_on_surface_ && surface_
                        ? surface_->project(state.position, subplane_).xi_des
                        : state.position;
    if (state_ == MissionState::kHold && suspended_approach_ && !hold_requested_ &&
        localization_ == LocalizationHealth::kOk)
    {
      suspended_approach_ = false;
      approach_reference_ = hold_point_;
      approach_speed_ = 0.0;
      transition(MissionState::kApproach, "odometry back; approach resumed");
    }
  }
  applyFailsafes(now_s_, true, 0.0);
  // The disturbance is estimated on the measurement, against the acceleration the vehicle was
  // given at its stamp; eq. (16) then acts on `fed`, the state predicted to when the setpoint
  // sent now takes effect (the measured one with prediction/enabled false).
  if (state.received_s > 0.0)
    predictor_.observeLatency(state.received_s - state.stamp_s);
  predictor_.advance(state.stamp_s);
  if (config_.prediction.enabled)
  {
    // The acceleration of the measured attitude: the model's vertical specific thrust along the
    // measured thrust axis (doc/surface_controller.md, "Disturbance observer").
    const Eigen::Vector3d applied = predictor_.appliedAcceleration();
    const Eigen::Vector3d& axis = state.thrust_axis;
    const bool upright = axis.allFinite() && axis.z() > std::cos(kMaxMeasuredTiltRad);
    Eigen::Vector3d measured = applied;
    if (upright)
      measured.head<2>() =
          (config_.feedback.gravity_mps2 + applied.z()) / axis.z() * axis.head<2>();
    disturbance_.updateWithApplied(state.velocity, applied, dt, upright ? &measured : nullptr,
                                   state.yaw_rad);
    if (upright)
      predictor_.measuredAcceleration(measured.head<2>(), state.yaw_rad);
  }
  else
    disturbance_.update(state.velocity, commanded_acceleration_, dt);
  VehicleState fed = state;
  predictor_.predict(state.position, state.velocity, disturbance_.estimate(), &fed.position,
                     &fed.velocity);

  ControlOutput out;
  const OperatorCommand command = guard_.current(now_s_);
  out.link_ok = guard_.linkOk(now_s_) && ground_link_ok_;
  const bool enabled = out.link_ok && command.enable;
  if (enabled)
    out.v_operator =
        shapeTangentialVelocity(Eigen::Vector2d(command.v2_mps, command.v3_mps), config_.input);
  const double omega = enabled ? shapeYawRate(command.yaw_rate_radps, config_.input) : 0.0;
  const bool has_input = out.v_operator.squaredNorm() > 0.0;

  if (state_ == MissionState::kTakingOff &&
      now_s_ - takeoff_start_s_ > config_.mission.takeoff_timeout_s)
    transition(MissionState::kIdle, "take-off did not end within takeoff_timeout_s");
  if (pending_capture_hold_)
  {
    pending_capture_hold_ = false;
    if (state_ == MissionState::kTakingOff)
      enterHold(state.position, false, "take-off complete");
  }

  Projection projection;
  if (surface_)
  {
    projection = surface_->project(fed.position, subplane_);
    subplane_ = projection.subplane;
    out.distance_to_surface_m = surface_->distance(state.position);
  }
  else
  {
    out.distance_to_surface_m = std::numeric_limits<double>::quiet_NaN();
  }

  // Mission transitions driven by the operator and the flight.
  const bool localized = localization_ == LocalizationHealth::kOk;
  out.localization = localization_;
  if (state_ == MissionState::kHold && hold_on_surface_ && !hold_requested_ && has_input &&
      localized)
    transition(MissionState::kTeleop, "operator input");
  else if (state_ == MissionState::kTeleop && !enabled)
    enterHold(projection.xi_des, true, out.link_ok ? "enable released" : "operator link lost");
  else if (state_ == MissionState::kTeleop && !has_input)
  {
    if (zero_input_since_s_ < 0.0)
      zero_input_since_s_ = now_s_;
    else if (now_s_ - zero_input_since_s_ >= config_.mission.zero_input_hold_delay_s &&
             state.velocity.norm() <= config_.mission.hold_capture_speed_mps)
      enterHold(projection.xi_des, true, "zero operator input");
  }
  if (state_ == MissionState::kTeleop && has_input)
    zero_input_since_s_ = -1.0;

  out.subplane = projection.subplane;
  Eigen::Vector3d a_ff = Eigen::Vector3d::Zero();
  switch (state_)
  {
    case MissionState::kLanding:
      out.landing_phase = landing_phase_;
      if (landing_phase_ == LandingPhase::kBackAway ||
          (landing_phase_ == LandingPhase::kHandover && !landing_blind_))
      {
        // Backing away, then holding there until the autopilot takes the landing over.
        const bool there = flyReference(dt, &out, &a_ff);
        if (landing_phase_ == LandingPhase::kBackAway &&
            ((there &&
              (state.position - approach_target_).norm() <= config_.mission.capture_distance_m &&
              state.velocity.norm() <= config_.mission.hold_capture_speed_mps) ||
             now_s_ > back_away_deadline_s_))
          landing_phase_ = LandingPhase::kHandover;
        out.landing_phase = landing_phase_;
        break;
      }
      [[fallthrough]];
    case MissionState::kIdle:
    case MissionState::kTakingOff:
      // The autopilot (or nobody) flies: no setpoint, and the yaw restarts from the current one.
      yaw_.reset(state.yaw_rad);
      disturbance_.reset(state.velocity);
      predictor_.reset();
      commanded_acceleration_.setZero();
      out.state = state_;
      out.xi_des = state.position;
      out.yaw_des_rad = state.yaw_rad;
      return out;
    case MissionState::kHold:
      out.xi_des = hold_point_;
      out.on_surface = hold_on_surface_;
      break;
    case MissionState::kApproach:
    {
      const bool there = flyReference(dt, &out, &a_ff);
      if (there && surface_->distance(state.position) <= config_.mission.capture_distance_m &&
          state.velocity.norm() <= config_.mission.hold_capture_speed_mps)
        enterHold(approach_target_, true, "on the surface");
      break;
    }
    case MissionState::kTeleop:
    {
      // The shaped input, slew-limited, then eqs. (10)-(14) and the projection into I.
      operator_velocity_ = slewTangentialVelocity(operator_velocity_, out.v_operator,
                                                  std::min(dt, kMaxStepS), config_.input);
      const FilteredVelocity filtered =
          filterVelocity(operator_velocity_, projection.edges, config_.filter,
                         Eigen::Vector2d(fed.velocity.dot(projection.frame.e2),
                                         fed.velocity.dot(projection.frame.e3)));
      // The fence brakes at once; its release comes back at the slew limit.
      reference_velocity_ = slewFencedVelocity(reference_velocity_, filtered, projection.edges,
                                               std::min(dt, kMaxStepS), config_.input);
      out.v_filtered = reference_velocity_;
      out.active_edges = filtered.active_edges;
      out.v_des = reference_velocity_.x() * projection.frame.e2 +
                  reference_velocity_.y() * projection.frame.e3;
      out.xi_des = projection.xi_des;
      out.on_surface = true;
      if (config_.feedback.curvature_feedforward)
        a_ff = surface_->curvatureAcceleration(projection, fed.velocity);
      break;
    }
  }
  out.state = state_;
  if (state_ != MissionState::kTeleop)
  {
    operator_velocity_.setZero();  // tele-operation starts from rest on the surface
    reference_velocity_.setZero();
  }

  out.disturbance = disturbance_.estimate();
  out.u = stateFeedback(out.xi_des, out.v_des, fed.position, fed.velocity, config_.feedback,
                        a_ff - out.disturbance);
  double automatic_yaw = 0.0;
  const bool has_automatic =
      surface_ && surface_->automaticYaw(state.position, projection, &automatic_yaw);
  const double automatic_rate =
      has_automatic ? surface_->automaticYawRate(projection, state.velocity) : 0.0;
  out.yaw_rate_cmd_radps =
      yaw_.update(static_cast<OrientationMode>(command.orientation_mode), omega, state.yaw_rad,
                  has_automatic, automatic_yaw, dt, automatic_rate);
  out.yaw_des_rad = yaw_.reference();
  const double acting_yaw = predictor_.predictYaw(state.yaw_rad);
  out.attitude = toAttitudeThrust(out.u, acting_yaw, config_.feedback);
  commanded_acceleration_ = accelerationOf(out.attitude, acting_yaw, config_.feedback);
  predictor_.commanded(commanded_acceleration_, out.yaw_rate_cmd_radps, acting_yaw);
  out.send_setpoint = true;
  return out;
}

}  // namespace control
}  // namespace surface_teleop
