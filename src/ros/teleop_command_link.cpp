#include "surface_teleop/ros/teleop_command_link.h"

#include <std_srvs/Trigger.h>

#include <algorithm>

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
teleop::Bytes serialized(const SetSurface::Request& request)
{
  teleop::Bytes bytes(ros::serialization::serializationLength(request));
  ros::serialization::OStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(stream, request);
  return bytes;
}

template <typename Message>
bool copySignature(const Message& message, teleop::Signature* signature)
{
  if (message.tag.size() != signature->tag.size())
    return false;
  signature->key_id = message.key_id;
  signature->counter = message.counter;
  std::copy(message.tag.begin(), message.tag.end(), signature->tag.begin());
  return true;
}

template <typename Message>
void setSignature(const teleop::Signature& signature, Message* message)
{
  message->key_id = signature.key_id;
  message->counter = signature.counter;
  message->tag.assign(signature.tag.begin(), signature.tag.end());
}
}  // namespace

CommandLinkParams readCommandLinkParams(const ParamReader& params, bool sender)
{
  CommandLinkParams link;
  params.read("auth/enabled", &link.enabled);
  if (!link.enabled)
    return link;
  params.require("auth/key_file", &link.key_file);
  if (!sender)
    return link;
  int key_id = -1;
  params.require("auth/key_id", &key_id);
  if (key_id < 1)
    throw ParameterError("parameter " + params.resolved("auth/key_id") +
                         " must be a positive key id of " + link.key_file);
  link.key_id = static_cast<std::uint32_t>(key_id);
  link.counter_file = link.key_file + "." + std::to_string(key_id) + ".counter";
  params.read("auth/counter_file", &link.counter_file);
  return link;
}

teleop::KeyRing loadKeyRing(const ParamReader& params, const CommandLinkParams& link)
{
  teleop::KeyRing keys;
  std::string reason;
  if (!keys.load(link.key_file, &reason))
    throw ParameterError("parameter " + params.resolved("auth/key_file") + ": " + reason);
  return keys;
}

teleop::CommandContent contentOf(const TeleopCommand& m)
{
  teleop::CommandContent c;
  c.stamp_sec = m.header.stamp.sec;
  c.stamp_nsec = m.header.stamp.nsec;
  c.sequence = m.sequence;
  c.v_tangential_2 = m.v_tangential_2;
  c.v_tangential_3 = m.v_tangential_3;
  c.yaw_rate = m.yaw_rate;
  c.orientation_mode = m.orientation_mode;
  c.stick_mapping = m.stick_mapping;
  c.enable = m.enable;
  return c;
}

teleop::ActionContent contentOf(const AuthenticatedAction::Request& m)
{
  teleop::ActionContent a;
  a.stamp_sec = m.stamp.sec;
  a.stamp_nsec = m.stamp.nsec;
  a.action = m.action;
  a.argument = m.surface;
  return a;
}

bool signatureOf(const TeleopCommand& command, teleop::Signature* signature)
{
  return copySignature(command, signature);
}

bool signatureOf(const AuthenticatedAction::Request& action, teleop::Signature* signature)
{
  return copySignature(action, signature);
}

std::unique_ptr<MessageSigner> MessageSigner::fromParameters(const ros::NodeHandle& private_nh)
{
  const ParamReader params(private_nh);
  const CommandLinkParams link = readCommandLinkParams(params, true);
  if (!link.enabled)
    return nullptr;
  const teleop::KeyRing keys = loadKeyRing(params, link);
  std::unique_ptr<MessageSigner> signer(new MessageSigner());
  std::string reason;
  if (!signer->signer_.open(keys, link.key_id, link.counter_file, &reason))
    throw ParameterError("parameter " + params.resolved("auth/key_id") + " or " +
                         params.resolved("auth/counter_file") + ": " + reason);
  return signer;
}

bool MessageSigner::sign(TeleopCommand* command, std::string* reason)
{
  std::lock_guard<std::mutex> lock(mutex_);
  teleop::Signature signature;
  if (!signer_.sign(teleop::Channel::kCommand, teleop::encode(contentOf(*command)), &signature,
                    reason))
    return false;
  setSignature(signature, command);
  return true;
}

bool MessageSigner::sign(AuthenticatedAction::Request* action, std::string* reason)
{
  std::lock_guard<std::mutex> lock(mutex_);
  teleop::Signature signature;
  if (!signer_.sign(teleop::Channel::kAction, teleop::encode(contentOf(*action)), &signature,
                    reason))
    return false;
  setSignature(signature, action);
  return true;
}

const char* actionServiceName(std::uint8_t action)
{
  switch (action)
  {
    case AuthenticatedAction::Request::TAKEOFF:
      return "takeoff";
    case AuthenticatedAction::Request::ENGAGE:
      return "engage";
    case AuthenticatedAction::Request::HOLD:
      return "hold";
    case AuthenticatedAction::Request::LAND:
      return "land";
    case AuthenticatedAction::Request::SET_SURFACE:
      return "set_surface";
  }
  return "";
}

MissionActionClient::MissionActionClient(const ros::NodeHandle& private_nh,
                                         const std::string& controller_ns)
  : controller_ns_(controller_ns), signer_(MessageSigner::fromParameters(private_nh))
{
}

bool MissionActionClient::callAuthenticated(AuthenticatedAction::Request request,
                                            std::string* message, double timeout_s)
{
  const std::string service = controller_ns_ + "/authenticated_action";
  request.stamp = ros::Time::now();
  if (!signer_->sign(&request, message))
    return false;
  AuthenticatedAction srv;
  srv.request = request;
  if (!ros::service::waitForService(service, ros::Duration(timeout_s)) ||
      !ros::service::call(service, srv))
  {
    *message = "no answer from " + service;
    return false;
  }
  *message = srv.response.message;
  return srv.response.success;
}

bool MissionActionClient::call(std::uint8_t action, std::string* message, double timeout_s)
{
  if (signer_)
  {
    AuthenticatedAction::Request request;
    request.action = action;
    return callAuthenticated(request, message, timeout_s);
  }
  if (action == AuthenticatedAction::Request::SET_SURFACE || !*actionServiceName(action))
  {
    *message = "action " + std::to_string(action) + " is not a Trigger service (see setSurface)";
    return false;
  }
  const std::string service = controller_ns_ + "/" + actionServiceName(action);
  std_srvs::Trigger srv;
  if (!ros::service::waitForService(service, ros::Duration(timeout_s)) ||
      !ros::service::call(service, srv))
  {
    *message = "no answer from " + service;
    return false;
  }
  *message = srv.response.message;
  return srv.response.success;
}

bool MissionActionClient::setSurface(const SetSurface::Request& surface, std::string* message,
                                     double timeout_s)
{
  if (signer_)
  {
    AuthenticatedAction::Request request;
    request.action = AuthenticatedAction::Request::SET_SURFACE;
    request.surface = serialized(surface);
    return callAuthenticated(request, message, timeout_s);
  }
  const std::string service = controller_ns_ + "/set_surface";
  SetSurface srv;
  srv.request = surface;
  if (!ros::service::waitForService(service, ros::Duration(timeout_s)) ||
      !ros::service::call(service, srv))
  {
    *message = "no answer from " + service;
    return false;
  }
  *message = srv.response.message;
  return srv.response.success;
}

}  // namespace ros_glue
}  // namespace surface_teleop
