// surface_controller: the paper's surface-constrained controller on the NUC.
// /state/odometry + /teleop/command in; DJI generic setpoints, status, markers out.
#include "surface_teleop/control/surface_controller.h"
#include "surface_teleop/ros/controller_conversions.h"
#include "surface_teleop/ros/param_reader.h"
#include "surface_teleop/ros/teleop_command_link.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <sensor_msgs/BatteryState.h>
#include <std_msgs/UInt8.h>
#include <std_srvs/Trigger.h>
#include <surface_teleop/DroneTaskControl.h>
#include <surface_teleop/EstimatorStatus.h>
#include <surface_teleop/SDKControlAuthority.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <sstream>

namespace surface_teleop
{
class SurfaceControllerNode
{
public:
  SurfaceControllerNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh)
  {
    readParameters();
    controller_ = std::make_unique<control::SurfaceController>(config_);
    controller_->setTransitionCallback(
        [this](control::MissionState from, control::MissionState to, const std::string& why)
        {
          ROS_INFO("mission: %s -> %s (%s)", control::toString(from).c_str(),
                   control::toString(to).c_str(), why.c_str());
        });
    std::string reason;
    if (!controller_->setSurface(initial_surface_, &reason))
      throw ros_glue::ParameterError("invalid parameter " + pnh_.resolveName("surface") + ": " +
                                     reason);
    ROS_INFO("surface_controller: %s", reason.c_str());

    setpoint_pub_ = nh_.advertise<sensor_msgs::Joy>("/dji_sdk/flight_control_setpoint_generic", 10);
    status_pub_ = pnh_.advertise<ControllerStatus>("status", 10);
    marker_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>("markers", 2, true);
    odometry_sub_ = nh_.subscribe("/state/odometry", 10, &SurfaceControllerNode::onOdometry, this,
                                  ros::TransportHints().tcpNoDelay());
    // TCP: roscpp does not re-establish a UDP link after a network outage (tested by
    // two_hosts.test); stale commands delivered after an outage are refused by the guard.
    // A deep queue: every command, forged ones included, is verified and counted even when
    // the machine stalls for a moment (a dropped message would be refused but not counted);
    // commands that arrive late are the guard's to refuse.
    command_sub_ = nh_.subscribe("/teleop/command", 200, &SurfaceControllerNode::onCommand, this,
                                 ros::TransportHints().tcpNoDelay());
    flight_status_sub_ =
        nh_.subscribe("/dji_sdk/flight_status", 10, &SurfaceControllerNode::onFlightStatus, this);
    // With ground-truth localization nobody publishes it: the health stays OK.
    estimator_status_sub_ =
        nh_.subscribe(estimator_status_topic_, 10, &SurfaceControllerNode::onEstimatorStatus, this);
    // Failsafe inputs: the autopilot's battery, and the ground station's view of its device.
    battery_sub_ =
        nh_.subscribe("/dji_sdk/battery_state", 10, &SurfaceControllerNode::onBattery, this);
    link_status_sub_ =
        nh_.subscribe("/teleop/link_status", 10, &SurfaceControllerNode::onLinkStatus, this);
    authority_client_ = nh_.serviceClient<SDKControlAuthority>("/dji_sdk/sdk_control_authority");
    task_client_ = nh_.serviceClient<DroneTaskControl>("/dji_sdk/drone_task_control");
    // With authentication, the plain services are not offered at all: a `rosservice call` from
    // any host could otherwise land or redirect the MAV.
    if (verifier_)
      services_ = {pnh_.advertiseService("authenticated_action",
                                         &SurfaceControllerNode::onAuthenticatedAction, this)};
    else
      services_ = {pnh_.advertiseService("set_surface", &SurfaceControllerNode::onSetSurface, this),
                   pnh_.advertiseService("takeoff", &SurfaceControllerNode::onTakeoff, this),
                   pnh_.advertiseService("engage", &SurfaceControllerNode::onEngage, this),
                   pnh_.advertiseService("hold", &SurfaceControllerNode::onHold, this),
                   pnh_.advertiseService("land", &SurfaceControllerNode::onLand, this)};
    if (verifier_)
      ROS_INFO("surface_controller: command link authenticated (%s)", link_.key_file.c_str());
    else
      ROS_WARN("surface_controller: auth/enabled is false: anyone on the network can command");
    watchdog_ = nh_.createTimer(ros::Duration(odometry_timeout_s_ / 2.0),
                                &SurfaceControllerNode::onWatchdog, this);
  }

private:
  void readParameters()
  {
    const ros_glue::ParamReader params(pnh_);
    config_ = ros_glue::readControllerConfig(params);
    initial_surface_ = ros_glue::readSurfaceSpec(params, "surface");
    params.read("frame_id", &frame_id_);
    odometry_timeout_s_ = config_.odometry_timeout_s;
    params.read("marker_rate_hz", &marker_rate_hz_);
    params.read("service_timeout_s", &service_timeout_s_);
    params.read("estimator_status_topic", &estimator_status_topic_);
    params.read("estimator_status_timeout_s", &estimator_status_timeout_s_);
    link_ = ros_glue::readCommandLinkParams(params, false);
    if (link_.enabled)
    {
      const teleop::KeyRing keys = ros_glue::loadKeyRing(params, link_);
      verifier_ = std::make_unique<teleop::Verifier>(keys);
      action_verifier_ = std::make_unique<teleop::Verifier>(keys);
    }
    params.read("auth/action_max_delay_s", &action_max_delay_s_);
    if (!(action_max_delay_s_ > 0.0) || action_max_delay_s_ > 60.0)
      throw ros_glue::ParameterError("parameter " + pnh_.resolveName("auth/action_max_delay_s") +
                                     " must be in (0, 60] s");
    params.warnUnusedParameters();
    if (!(estimator_status_timeout_s_ > 0.0) || estimator_status_timeout_s_ > 10.0)
      throw ros_glue::ParameterError("parameter " + pnh_.resolveName("estimator_status_timeout_s") +
                                     " must be in (0, 10] s");
    if (!(marker_rate_hz_ > 0.0) || marker_rate_hz_ > 100.0)
      throw ros_glue::ParameterError("parameter " + pnh_.resolveName("marker_rate_hz") +
                                     " must be in (0, 100] Hz");
    if (!(service_timeout_s_ > 0.0))
      throw ros_glue::ParameterError("parameter " + pnh_.resolveName("service_timeout_s") +
                                     " must be positive");
  }

  // The identified autopilot response, logged when the identification first answers and when
  // its time constant or its total delay moves by 20 ms or more from what was logged (the
  // command latency in use also follows the measured localization latency's jitter).
  void logIdentifiedResponse()
  {
    const control::StatePredictor& p = controller_->predictor();
    const control::ResponseIdentifier& id = p.identifier();
    if (!id.ready())
      return;
    const double delay_s = id.meanDelay();
    if (logged_response_ && std::abs(p.attitudeTimeConstant() - logged_time_constant_s_) < 0.02 &&
        std::abs(delay_s - logged_delay_s_) < 0.02)
      return;
    logged_response_ = true;
    logged_time_constant_s_ = p.attitudeTimeConstant();
    logged_delay_s_ = delay_s;
    ROS_INFO(
        "surface_controller: autopilot response identified: attitude time constant %.2f s "
        "(pitch %.2f, roll %.2f), total delay %.3f s: command latency %.3f s over the "
        "localization's %.3f s",
        p.attitudeTimeConstant(), id.timeConstant(0), id.timeConstant(1), delay_s,
        p.commandLatency(), p.localizationLatency());
  }

  void onOdometry(const nav_msgs::Odometry& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    control::VehicleState state = ros_glue::fromMessage(msg);
    state.received_s = ros::Time::now().toSec();  // maps the other inputs onto its stamps
    if (!state.position.allFinite() || !state.velocity.allFinite() || !std::isfinite(state.yaw_rad))
    {
      ROS_ERROR_THROTTLE(1.0, "surface_controller: non-finite odometry ignored");
      return;
    }
    const double dt = has_state_ ? state.stamp_s - last_state_.stamp_s : 0.0;
    if (has_state_ && dt <= 0.0)
    {
      ROS_WARN_THROTTLE(1.0, "surface_controller: odometry not newer than the last one, ignored");
      return;
    }
    last_state_ = state;
    has_state_ = true;
    last_odometry_time_ = ros::Time::now();
    output_ = controller_->update(state, dt);
    const ros::Time now = ros::Time::now();
    if (output_.send_setpoint)
      setpoint_pub_.publish(ros_glue::toSetpoint(output_, now));
    status_pub_.publish(
        withLinkCounts(ros_glue::toStatus(output_, *controller_, true, now, frame_id_)));
    logIdentifiedResponse();
    if ((now - last_markers_).toSec() >= 1.0 / marker_rate_hz_)
    {
      marker_pub_.publish(
          ros_glue::toMarkers(*controller_->surface(), output_, state, now, frame_id_));
      last_markers_ = now;
    }
  }

  void onCommand(const ros::MessageEvent<const TeleopCommand>& event)
  {
    const TeleopCommand& msg = *event.getConstMessage();
    std::lock_guard<std::mutex> lock(mutex_);
    std::string reason;
    if (verifier_)
    {
      const teleop::Refusal refusal = verify(msg);
      if (refusal != teleop::Refusal::kNone)
      {
        ++auth_refused_commands_;
        ROS_WARN_THROTTLE(1.0, "surface_controller: command from %s refused: %s (%u refused)",
                          event.getPublisherName().c_str(), teleop::toString(refusal),
                          controller_->rejectedCommands() + auth_refused_commands_);
        return;
      }
    }
    if (!controller_->onOperatorCommand(ros_glue::fromMessage(msg), ros::Time::now().toSec(),
                                        &reason))
      ROS_WARN_THROTTLE(1.0,
                        "surface_controller: operator command from %s refused: %s (%u refused)",
                        event.getPublisherName().c_str(), reason.c_str(),
                        controller_->rejectedCommands() + auth_refused_commands_);
  }

  teleop::Refusal verify(const TeleopCommand& msg)
  {
    teleop::Signature signature;
    if (!ros_glue::signatureOf(msg, &signature))
    {
      ++untagged_commands_;
      return teleop::Refusal::kBadTag;
    }
    return verifier_->verify(teleop::Channel::kCommand, teleop::encode(ros_glue::contentOf(msg)),
                             signature);
  }

  ControllerStatus withLinkCounts(ControllerStatus status) const
  {
    status.link_authenticated = static_cast<bool>(verifier_);
    status.commands_rejected += auth_refused_commands_;
    if (verifier_)
    {
      status.commands_refused_unknown_key = verifier_->refusedCount(teleop::Refusal::kUnknownKey);
      status.commands_refused_bad_tag =
          verifier_->refusedCount(teleop::Refusal::kBadTag) + untagged_commands_;
      status.commands_refused_replay = verifier_->refusedCount(teleop::Refusal::kReplay);
    }
    status.commands_refused_stale = controller_->commandGuard().staleCount();
    status.commands_refused_future = controller_->commandGuard().futureCount();
    status.actions_accepted = actions_accepted_;
    status.actions_refused = actions_refused_;
    return status;
  }

  // Authentication first (tag, key, counter), then the stamp against the command link's
  // usual delay, then the action itself, exactly as the plain service would carry it out.
  bool onAuthenticatedAction(
      ros::ServiceEvent<AuthenticatedAction::Request, AuthenticatedAction::Response>& event)
  {
    const AuthenticatedAction::Request& req = event.getRequest();
    AuthenticatedAction::Response& res = event.getResponse();
    const std::string action = ros_glue::actionServiceName(req.action);
    std::string refusal;
    SetSurface::Request surface;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      teleop::Signature signature;
      const teleop::Refusal auth =
          ros_glue::signatureOf(req, &signature)
              ? action_verifier_->verify(teleop::Channel::kAction,
                                         teleop::encode(ros_glue::contentOf(req)), signature)
              : teleop::Refusal::kBadTag;
      if (auth != teleop::Refusal::kNone)
        refusal = teleop::toString(auth);
      else if (action.empty())
        refusal = "unknown action " + std::to_string(req.action);
      else if (!controller_->commandGuard().stampPlausible(req.key_id, req.stamp.toSec(),
                                                           ros::Time::now().toSec(),
                                                           action_max_delay_s_, &refusal))
        refusal = "stamp " + refusal;
      else if (req.action == AuthenticatedAction::Request::SET_SURFACE &&
               !deserialize(req.surface, &surface))
        refusal = "malformed surface";
      if (!refusal.empty())
      {
        ++actions_refused_;
        res.success = false;
        res.message = action + " refused: " + refusal;
        ROS_WARN("surface_controller: %s from %s refused: %s",
                 action.empty() ? "action" : action.c_str(), event.getCallerName().c_str(),
                 refusal.c_str());
        return true;
      }
      ++actions_accepted_;
    }
    ROS_INFO("surface_controller: %s requested by %s", action.c_str(),
             event.getCallerName().c_str());
    std_srvs::Trigger::Request trigger;
    std_srvs::Trigger::Response answer;
    switch (req.action)
    {
      case AuthenticatedAction::Request::TAKEOFF:
        onTakeoff(trigger, answer);
        break;
      case AuthenticatedAction::Request::ENGAGE:
        onEngage(trigger, answer);
        break;
      case AuthenticatedAction::Request::HOLD:
        onHold(trigger, answer);
        break;
      case AuthenticatedAction::Request::LAND:
        onLand(trigger, answer);
        break;
      case AuthenticatedAction::Request::SET_SURFACE:
      {
        SetSurface::Response surface_answer;
        onSetSurface(surface, surface_answer);
        answer.success = surface_answer.success;
        answer.message = surface_answer.message;
        break;
      }
    }
    res.success = answer.success;
    res.message = answer.message;
    return true;
  }

  static bool deserialize(const std::vector<std::uint8_t>& bytes, SetSurface::Request* surface)
  {
    try
    {
      std::vector<std::uint8_t> copy(bytes);
      ros::serialization::IStream stream(copy.data(), static_cast<std::uint32_t>(copy.size()));
      ros::serialization::deserialize(stream, *surface);
      return stream.getLength() == 0;
    }
    catch (const ros::serialization::StreamOverrunException&)
    {
      return false;
    }
  }

  void onFlightStatus(const std_msgs::UInt8& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    controller_->onFlightStatus(static_cast<control::FlightStatus>(msg.data),
                                ros::Time::now().toSec());
  }

  void onEstimatorStatus(const EstimatorStatus& msg)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      last_estimator_status_ = ros::Time::now();
      has_estimator_status_ = true;
      const auto health = msg.health <= EstimatorStatus::HEALTH_LOST
                              ? static_cast<control::LocalizationHealth>(msg.health)
                              : control::LocalizationHealth::kLost;
      controller_->onLocalizationHealth(health, msg.reason);
      checkFailsafes(ros::Time::now());
    }
    landIfWanted();
  }

  // sensor_msgs/BatteryState's percentage is 0-1; a driver that publishes 0-100 (above 1) is
  // read as percent. A NaN (unknown) keeps the last reading.
  void onBattery(const sensor_msgs::BatteryState& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double p = msg.percentage;
    controller_->onBattery(p > 1.0 ? p : 100.0 * p);
  }

  // ground_station_joystick's diagnostics: ERROR (no device, the RC receiver's failsafe) is a
  // lost operator link, whatever the commands still say (they carry enable = false).
  void onLinkStatus(const diagnostic_msgs::DiagnosticArray& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const diagnostic_msgs::DiagnosticStatus& status : msg.status)
      controller_->onGroundStationLink(status.level < diagnostic_msgs::DiagnosticStatus::ERROR,
                                       status.message);
  }

  // The failsafes at `now`; each change of the action or of its triggers is logged once.
  void checkFailsafes(const ros::Time& now)
  {
    const control::FailsafeStatus& f = controller_->checkFailsafes(now.toSec());
    const int key = static_cast<int>(f.action) * 16 + f.link_lost * 8 + f.odometry_lost * 4 +
                    f.battery_low * 2 + f.battery_critical;
    if (key == last_failsafe_key_)
      return;
    last_failsafe_key_ = key;
    if (f.action == control::FailsafeAction::kLand)
      ROS_ERROR("surface_controller: failsafe %s", f.reason.c_str());
    else if (f.action != control::FailsafeAction::kNone)
      ROS_WARN("surface_controller: failsafe %s: %s", control::toString(f.action).c_str(),
               f.reason.c_str());
    else
      ROS_INFO("surface_controller: no failsafe active");
  }

  // Once the controller has backed away (or has no pose to back away on), the autopilot's own
  // landing (vertical, on its velocity aiding) takes over.
  void landIfWanted()
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!controller_->landingWanted() || landing_call_pending_)
        return;
      landing_call_pending_ = true;
    }
    std::string reason;
    const bool accepted = callTask(DroneTaskControl::Request::TASK_LAND, &reason);
    std::lock_guard<std::mutex> lock(mutex_);
    landing_call_pending_ = false;
    if (accepted && controller_->landingWanted())
      controller_->landingStarted();
    else if (!accepted)
      ROS_ERROR_THROTTLE(1.0, "surface_controller: landing refused: %s", reason.c_str());
  }

  // Without odometry there is nothing to control: no setpoint is sent, so the autopilot levels
  // the vehicle (DJI's behaviour when the stream stops); the operator is told.
  void onWatchdog(const ros::TimerEvent&)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      watchdog(ros::Time::now());
    }
    landIfWanted();
  }

  void watchdog(const ros::Time& now)
  {
    if (has_estimator_status_ &&
        (now - last_estimator_status_).toSec() > estimator_status_timeout_s_ &&
        controller_->localizationHealth() == control::LocalizationHealth::kOk)
    {
      ROS_ERROR("surface_controller: no %s for %.2f s", estimator_status_topic_.c_str(),
                (now - last_estimator_status_).toSec());
      controller_->onLocalizationHealth(control::LocalizationHealth::kDegraded,
                                        "no estimator status");
    }
    checkFailsafes(now);
    if (has_state_ && (now - last_odometry_time_).toSec() <= odometry_timeout_s_)
      return;
    if (controller_->state() != control::MissionState::kIdle)
      ROS_ERROR_THROTTLE(1.0, "surface_controller: no /state/odometry for %.2f s: no setpoint sent",
                         has_state_ ? (now - last_odometry_time_).toSec() : -1.0);
    control::ControlOutput stale = output_;
    stale.send_setpoint = false;
    stale.state = controller_->state();
    status_pub_.publish(
        withLinkCounts(ros_glue::toStatus(stale, *controller_, false, now, frame_id_)));
  }

  // Calls an autopilot service; false with the reason when it is not there, did not answer
  // or refused (then with its ack_data, which says why: doc/m100_sim.md for the simulator's).
  template <typename Service>
  bool callAutopilot(ros::ServiceClient& client, Service& srv, const std::string& what,
                     std::string* reason)
  {
    const std::string name = client.getService();
    if (!client.waitForExistence(ros::Duration(service_timeout_s_)))
    {
      std::ostringstream out;
      out << "autopilot service " << name << " not available within " << service_timeout_s_
          << " s (" << what << ")";
      *reason = out.str();
    }
    else if (!client.call(srv))
      *reason = "autopilot did not answer " + what + " on " + name;
    else if (!srv.response.result)
      *reason = "autopilot refused " + what + " on " + name + " (ack_data " +
                std::to_string(srv.response.ack_data) + ")";
    else
      return true;
    return false;
  }

  bool callAuthority(std::string* reason)
  {
    SDKControlAuthority srv;
    srv.request.control_enable = SDKControlAuthority::Request::REQUEST_CONTROL;
    if (!callAutopilot(authority_client_, srv, "the control authority", reason))
      return false;
    has_authority_ = true;
    return true;
  }

  bool callTask(std::uint8_t task, std::string* reason)
  {
    DroneTaskControl srv;
    srv.request.task = task;
    return callAutopilot(task_client_, srv, "task " + std::to_string(task), reason);
  }

  bool onSetSurface(SetSurface::Request& req, SetSurface::Response& res)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const control::SurfaceSpec spec = ros_glue::fromMessage(req);
    res.success = controller_->setSurface(spec, &res.message);
    if (res.success)
    {
      ros_glue::writeSurfaceSpec(pnh_, "surface", spec);
      ROS_INFO("surface_controller: %s", res.message.c_str());
    }
    else
      ROS_WARN("surface_controller: %s", res.message.c_str());
    return true;
  }

  bool onTakeoff(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
  {
    // The autopilot is called without the lock: the control loop keeps running meanwhile.
    std::string reason;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      res.success = controller_->canTakeoff(&reason);
      if (res.success &&
          (!has_state_ || (ros::Time::now() - last_odometry_time_).toSec() > odometry_timeout_s_))
      {
        res.success = false;
        reason = "take-off needs the vehicle's state: no recent /state/odometry";
      }
    }
    res.success = res.success && callAuthority(&reason) &&
                  callTask(DroneTaskControl::Request::TASK_TAKEOFF, &reason);
    std::lock_guard<std::mutex> lock(mutex_);
    if (res.success && controller_->canTakeoff(&reason))
    {
      controller_->takeoffStarted(ros::Time::now().toSec());
      reason = "taking off";
    }
    res.message = reason;
    return true;
  }

  bool onEngage(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
  {
    // A controller restarted in the air must get the authority back before its setpoints count.
    res.success = has_authority_ || callAuthority(&res.message);
    std::lock_guard<std::mutex> lock(mutex_);
    res.success = res.success && controller_->requestEngage(&res.message);
    return true;
  }

  bool onHold(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    res.success = controller_->requestHold(&res.message);
    return true;
  }

  bool onLand(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res)
  {
    // The autopilot's task is called once the MAV has backed away (landIfWanted()).
    std::lock_guard<std::mutex> lock(mutex_);
    res.success = controller_->requestLanding("land requested", &res.message);
    return true;
  }

  ros::NodeHandle nh_;
  ros::NodeHandle pnh_;
  control::ControllerConfig config_;
  control::SurfaceSpec initial_surface_;
  std::string frame_id_ = "map";
  double odometry_timeout_s_ = 0.2;
  double marker_rate_hz_ = 5.0;
  double service_timeout_s_ = 2.0;
  std::string estimator_status_topic_ = "/state_estimator/status";
  double estimator_status_timeout_s_ = 1.0;
  bool has_estimator_status_ = false;
  ros::Time last_estimator_status_;
  bool landing_call_pending_ = false;
  int last_failsafe_key_ = 0;
  ros_glue::CommandLinkParams link_;
  // Commands and actions: one verifier each (the same keys), so that each counts its own.
  std::unique_ptr<teleop::Verifier> verifier_;  // null: auth/enabled false
  std::unique_ptr<teleop::Verifier> action_verifier_;
  double action_max_delay_s_ = 2.0;
  std::uint32_t auth_refused_commands_ = 0;
  std::uint32_t untagged_commands_ = 0;  // no 32-byte tag at all: counted as a bad tag
  std::uint32_t actions_accepted_ = 0, actions_refused_ = 0;

  std::unique_ptr<control::SurfaceController> controller_;
  control::ControlOutput output_;
  control::VehicleState last_state_;
  bool has_state_ = false;
  bool logged_response_ = false;
  double logged_time_constant_s_ = 0.0;
  double logged_delay_s_ = 0.0;
  ros::Time last_odometry_time_;
  ros::Time last_markers_;

  ros::Publisher setpoint_pub_, status_pub_, marker_pub_;
  ros::Subscriber odometry_sub_, command_sub_, flight_status_sub_, estimator_status_sub_;
  ros::Subscriber battery_sub_, link_status_sub_;
  ros::ServiceClient authority_client_, task_client_;
  std::vector<ros::ServiceServer> services_;
  ros::Timer watchdog_;
  std::atomic<bool> has_authority_{false};
  std::mutex mutex_;  // serialises the controller between the spinner's threads
};

}  // namespace surface_teleop

int main(int argc, char** argv)
{
  ros::init(argc, argv, "surface_controller");
  // Held outside the try: destroying the last NodeHandle shuts roscpp down, and its logging
  // with it, which would swallow the fatal message below.
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try
  {
    surface_teleop::SurfaceControllerNode node(nh, pnh);
    // Two threads: a service call to the autopilot never stalls the control loop.
    ros::AsyncSpinner spinner(2);
    spinner.start();
    ros::waitForShutdown();
  }
  catch (const std::exception& e)
  {
    ROS_FATAL("surface_controller: %s", e.what());
    return 1;
  }
  return 0;
}
