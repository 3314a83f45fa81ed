#include "surface_teleop/ros/param_reader.h"

namespace surface_teleop
{
namespace ros_glue
{
namespace
{
// "a/b/c" -> "a/b"; "a" -> "".
std::string parentOf(const std::string& name)
{
  const std::size_t slash = name.find_last_of('/');
  return slash == std::string::npos ? std::string() : name.substr(0, slash);
}
}  // namespace

void ParamReader::read(const std::string& name, Eigen::Vector3d* value) const
{
  if (!has(name))
    return;
  std::vector<double> v;
  if (!nh_.getParam(name, v) || v.size() != 3)
    throw ParameterError("parameter " + resolved(name) + " must be a list of 3 numbers [x, y, z]");
  *value = Eigen::Vector3d(v[0], v[1], v[2]);
}

std::vector<std::string> ParamReader::unusedParameters() const
{
  std::vector<std::string> all, unused;
  ros::param::getParamNames(all);
  const std::string prefix = nh_.getNamespace() + "/";
  for (const std::string& full : all)
  {
    if (full.compare(0, prefix.size(), prefix) != 0)
      continue;
    const std::string name = full.substr(prefix.size());
    // Used when it was looked up itself, or as a part of a block that was (a list, a dict).
    bool used = false;
    for (std::string part = name; !used && !part.empty(); part = parentOf(part))
      used = looked_up_->count(part) != 0;
    if (!used)
      unused.push_back(name);
  }
  return unused;
}

void ParamReader::warnUnusedParameters() const
{
  for (const std::string& name : unusedParameters())
    ROS_WARN("unknown parameter %s ignored (misspelled, or a value where a block is expected?)",
             resolved(name).c_str());
}

}  // namespace ros_glue
}  // namespace surface_teleop
