#include "surface_teleop/teleop/input_sources.h"
#include "surface_teleop/teleop/serial_setup.h"

#include <fcntl.h>

namespace surface_teleop
{
namespace teleop
{
SbusSource::SbusSource(const Config& config)
  : config_(config),
    stream_(config.device, O_RDWR | O_NOCTTY, configureSbusSerial),
    decoder_(config.decoder)
{
}

void SbusSource::waitForData(int timeout_ms) const
{
  stream_.waitForData(timeout_ms);
}

void SbusSource::update(double now_s)
{
  std::vector<std::uint8_t> bytes;
  const DeviceStream::UpdateResult result = stream_.update(now_s, &bytes);
  if (result.opened)
  {
    decoder_.reset();
    frame_since_open_ = false;
  }
  applyBytes(bytes.data(), bytes.size(), now_s);
  if (result.closed)
  {
    frame_since_open_ = false;
  }
}

void SbusSource::applyBytes(const std::uint8_t* data, std::size_t size, double now_s)
{
  std::vector<SbusFrame> frames;
  decoder_.feed(data, size, now_s, &frames);
  for (const SbusFrame& frame : frames)
  {
    // An invalid frame is not applied: if no valid one follows, the link goes silent and is
    // declared lost like any other silence.
    if (!plausible(frame))
    {
      ++out_of_calibration_frames_;
      continue;
    }
    last_frame_ = frame;
    frame_since_open_ = true;
    last_frame_s_ = now_s;
  }
}

bool SbusSource::plausible(const SbusFrame& frame) const
{
  // A receiver in failsafe sends its failsafe values: the flag is what counts.
  if (frame.failsafe)
    return true;
  std::vector<int> bound(config_.stick_channels.begin(), config_.stick_channels.end());
  bound.insert(bound.end(), {config_.enable_channel, config_.orientation_mode_channel,
                             config_.stick_mapping_channel});
  for (const int channel : bound)
  {
    if (channel > 0 && !config_.calibration.channels[channel - 1].plausible(
                           frame.channels[channel - 1], config_.calibration_margin))
      return false;
  }
  return true;
}

bool SbusSource::switchOn(int channel) const
{
  return channel > 0 && config_.calibration.channels[channel - 1].normalize(
                            last_frame_.channels[channel - 1]) > config_.switch_threshold;
}

OperatorInput SbusSource::input() const
{
  OperatorInput input;
  for (std::size_t i = 0; i < kStickAxisCount; ++i)
  {
    const int channel = config_.stick_channels[i];
    if (channel > 0)
    {
      input.sticks[i] =
          config_.calibration.channels[channel - 1].normalize(last_frame_.channels[channel - 1]);
    }
  }
  input.enable = frame_since_open_ && switchOn(config_.enable_channel);
  input.orientation_mode =
      config_.orientation_mode_channel > 0
          ? (switchOn(config_.orientation_mode_channel) ? OrientationMode::kAutomatic
                                                        : OrientationMode::kAbsolute)
          : config_.initial.orientation_mode;
  input.stick_mapping = config_.stick_mapping_channel > 0 ? (switchOn(config_.stick_mapping_channel)
                                                                 ? StickMappingId::kTunnel
                                                                 : StickMappingId::kVerticalSurface)
                                                          : config_.initial.stick_mapping;
  return input;
}

LinkHealth SbusSource::health(double now_s) const
{
  LinkHealth health;
  const SbusDecoder::Stats& stats = decoder_.stats();
  health.values = {{"device", stream_.path()},
                   {"frames", std::to_string(stats.frames)},
                   {"discarded_bytes", std::to_string(stats.discarded_bytes)},
                   {"truncated_frames", std::to_string(stats.truncated_frames)},
                   {"out_of_calibration_frames", std::to_string(out_of_calibration_frames_)}};
  if (frame_since_open_)
  {
    // For calibration: the raw values, read with the sticks at their ends and centre.
    std::string raw;
    for (const std::uint16_t value : last_frame_.channels)
    {
      raw += (raw.empty() ? "" : " ") + std::to_string(value);
    }
    health.values.emplace_back("raw_channels", raw);
  }
  if (!stream_.isOpen())
  {
    health.state = LinkState::kNoDevice;
    health.detail = stream_.status();
  }
  else if (!frame_since_open_)
  {
    health.state = LinkState::kNoData;
    health.detail = "opened, no valid SBUS frame yet";
  }
  else
  {
    health.input_age_s = now_s - last_frame_s_;
    if (last_frame_.failsafe)
    {
      health.state = LinkState::kFailsafe;
      health.detail = "receiver in failsafe: transmitter lost";
    }
    else if (last_frame_.frame_lost)
    {
      health.state = LinkState::kFrameLost;
      health.detail = "receiver reports a lost frame";
    }
    else
    {
      health.state = LinkState::kOk;
    }
  }
  return health;
}

std::vector<std::string> SbusSource::takeNotices()
{
  return stream_.takeNotices();
}

}  // namespace teleop
}  // namespace surface_teleop
