// Reads rosparams into the core Config structs: a value absent from the parameter server keeps
// the struct's default; a value of the wrong type is an error that names the parameter.
// Used once at node start-up (not thread-safe with respect to the NodeHandle's callbacks).
#pragma once

#include <ros/ros.h>

#include <Eigen/Core>

#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace ros_glue
{
// Thrown when a parameter is present but unusable; what() names it.
class ParameterError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

class ParamReader
{
public:
  explicit ParamReader(const ros::NodeHandle& nh)
    : nh_(nh), looked_up_(std::make_shared<std::set<std::string>>())
  {
  }

  // Fills `value` from `name` when set; throws ParameterError on a wrong type.
  template <typename T>
  void read(const std::string& name, T* value) const
  {
    if (!has(name))
      return;
    T read_value;
    if (!nh_.getParam(name, read_value))
      throw ParameterError("parameter " + resolved(name) + " has the wrong type");
    *value = read_value;
  }

  void read(const std::string& name, Eigen::Vector3d* value) const;

  // `name` must be set; throws ParameterError naming it otherwise.
  template <typename T>
  void require(const std::string& name, T* value) const
  {
    if (!has(name))
      throw ParameterError("missing required parameter " + resolved(name));
    read(name, value);
  }

  std::string resolved(const std::string& name) const
  {
    return nh_.resolveName(name);
  }
  bool has(const std::string& name) const
  {
    looked_up_->insert(name);
    return nh_.hasParam(name);
  }

  // Declares `name` (a parameter or a block) as someone else's: never reported unused.
  void ignore(const std::string& name) const
  {
    looked_up_->insert(name);
  }

  // The parameters of this namespace that nothing looked up (relative names): misspelled
  // keys, or a string where a block was expected. Copies of a reader share what they saw.
  std::vector<std::string> unusedParameters() const;
  // Warns once per unused parameter, naming it: the node starts, but the user sees the typo.
  void warnUnusedParameters() const;
  const ros::NodeHandle& nodeHandle() const
  {
    return nh_;
  }

private:
  ros::NodeHandle nh_;
  std::shared_ptr<std::set<std::string>> looked_up_;
};

}  // namespace ros_glue
}  // namespace surface_teleop
