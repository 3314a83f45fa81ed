// The authenticated command link on the ROS side (doc/command_link.md): parameters, message
// <-> authenticated content, the signer every sender uses (ground station, scripted tools, the
// operator panel, the cylinder detector's Accept) and the controller's verifier.
//
// Parameters, in the node's private namespace:
//   auth/enabled (bool, true): authenticate; false sends and accepts unauthenticated messages
//   auth/key_file (string, required when enabled): the pre-shared key file (mode 0600)
//   auth/key_id (int, per sender): which key of the file this sender signs with
//   auth/counter_file (string, "<key_file>.<key_id>.counter"): the sender's persisted counter
#pragma once

#include "surface_teleop/ros/param_reader.h"
#include "surface_teleop/teleop/command_auth.h"

#include <ros/ros.h>
#include <surface_teleop/AuthenticatedAction.h>
#include <surface_teleop/SetSurface.h>
#include <surface_teleop/TeleopCommand.h>

#include <memory>
#include <mutex>
#include <string>

namespace surface_teleop
{
namespace ros_glue
{
struct CommandLinkParams
{
  bool enabled = true;
  std::string key_file;
  std::uint32_t key_id = 0;
  std::string counter_file;
};

// Reads auth/*; `sender` also reads auth/key_id and auth/counter_file. Throws ParameterError
// naming the parameter (a missing or world-readable key file included) when enabled.
CommandLinkParams readCommandLinkParams(const ParamReader& params, bool sender);
// The key file of `params`; throws ParameterError naming auth/key_file when it is unusable.
teleop::KeyRing loadKeyRing(const ParamReader& params, const CommandLinkParams& link);

teleop::CommandContent contentOf(const TeleopCommand& command);
teleop::ActionContent contentOf(const AuthenticatedAction::Request& action);
// The message's authentication fields; false when the tag is not 32 bytes long.
bool signatureOf(const TeleopCommand& command, teleop::Signature* signature);
bool signatureOf(const AuthenticatedAction::Request& action, teleop::Signature* signature);

// Signs commands and actions with the sender's key. Thread-safe.
class MessageSigner
{
public:
  // From the private parameters auth/*; nullptr when auth/enabled is false. Throws
  // ParameterError naming the parameter.
  static std::unique_ptr<MessageSigner> fromParameters(const ros::NodeHandle& private_nh);

  // False (and the reason) when the counter could not be persisted: the message must not be
  // sent.
  bool sign(TeleopCommand* command, std::string* reason);
  bool sign(AuthenticatedAction::Request* action, std::string* reason);

private:
  MessageSigner() = default;
  std::mutex mutex_;
  teleop::Signer signer_;
};

// Calls the controller's mission actions: through its authenticated service with auth on, its
// plain services (Trigger, SetSurface) with auth off. For the operator panel and the cylinder
// detector's Accept. Thread-safe (the signer serialises); blocking (use it off the GUI thread).
class MissionActionClient
{
public:
  // `private_nh` holds auth/*; `controller_ns` is the controller's node name.
  MissionActionClient(const ros::NodeHandle& private_nh,
                      const std::string& controller_ns = "/surface_controller");

  // The controller's answer; false and the reason when it refused or did not answer within
  // `timeout_s`.
  bool call(std::uint8_t action, std::string* message, double timeout_s = 5.0);
  bool setSurface(const SetSurface::Request& surface, std::string* message, double timeout_s = 5.0);

private:
  bool callAuthenticated(AuthenticatedAction::Request request, std::string* message,
                         double timeout_s);

  ros::NodeHandle nh_;
  std::string controller_ns_;
  std::unique_ptr<MessageSigner> signer_;
};

// The plain service of an action (takeoff, engage, hold, land, set_surface).
const char* actionServiceName(std::uint8_t action);

}  // namespace ros_glue
}  // namespace surface_teleop
