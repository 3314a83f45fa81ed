// The three operator input devices behind one interface: a Linux joystick, an RC receiver
// over SBUS, and (fallback for someone without either) the keyboard of the terminal. Each
// turns its device into an OperatorInput (normalized sticks, enable, switches) and reports
// its LinkHealth; StickMapper and LinkSupervisor do the rest.
// Not thread-safe: a node calls waitForData() and update() from one reader thread and
// input() / health() from another under its own mutex (waitForData() touches no state that
// input() or health() read).
#pragma once

#include "surface_teleop/teleop/device_stream.h"
#include "surface_teleop/teleop/js_event_parser.h"
#include "surface_teleop/teleop/link_health.h"
#include "surface_teleop/teleop/sbus_calibration.h"
#include "surface_teleop/teleop/sbus_decoder.h"
#include "surface_teleop/teleop/stick_mapper.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace surface_teleop
{
namespace teleop
{
class InputSource
{
public:
  virtual ~InputSource() = default;

  // Blocks at most timeout_ms until the device has something to read.
  virtual void waitForData(int timeout_ms) const = 0;
  // Non-blocking: reads what is available, reopens a lost device when due.
  virtual void update(double now_s) = 0;
  virtual OperatorInput input() const = 0;
  virtual LinkHealth health(double now_s) const = 0;
  // Log lines (device opened, lost, set-up notes), each returned once.
  virtual std::vector<std::string> takeNotices() = 0;
};

// Flips on each press; the level the device reports at open is adopted without a flip, so
// that a button held while the device is plugged in does not switch a mode.
class ToggleLatch
{
public:
  explicit ToggleLatch(bool initial_state = false);
  void update(bool pressed, bool is_initial_report);
  bool state() const
  {
    return state_;
  }

private:
  bool state_;
  bool pressed_ = false;
};

// Initial state of the two switches, used until the operator changes them (or for good when
// the device has no control bound to them).
struct InitialModes
{
  OrientationMode orientation_mode = OrientationMode::kAbsolute;
  StickMappingId stick_mapping = StickMappingId::kVerticalSurface;
};

class JoystickSource : public InputSource
{
public:
  struct AxisBinding
  {
    int number = -1;        // js axis number; < 0: not bound (the stick reads 0)
    bool reversed = false;  // the kernel reports "up" as negative on most gamepads
  };
  // Defaults: the Linux xpad layout of an Xbox-style gamepad (axes 0/1 left stick, 3/4 right
  // stick; buttons 0 A, 3 Y, 5 right shoulder).
  struct Config
  {
    DeviceStream::Config device{"/dev/input/js0", ReopenBackoff::Config()};
    std::array<AxisBinding, kStickAxisCount> axes{
        {{0, false}, {1, true}, {3, false}, {4, true}}};  // left x, left y, right x, right y
    int enable_button = 5;                                // dead-man
    bool enable_toggles = false;      // false: enabled while held; true: press on, press off
    int orientation_mode_button = 0;  // toggles absolute / automatic; < 0: none
    int stick_mapping_button = 3;     // toggles vertical surface / tunnel; < 0: none
    InitialModes initial;
  };

  explicit JoystickSource(const Config& config);

  void waitForData(int timeout_ms) const override;
  void update(double now_s) override;
  OperatorInput input() const override;
  LinkHealth health(double now_s) const override;
  std::vector<std::string> takeNotices() override;

  // The parsing and state part of update(), without the device.
  void applyEvents(const std::vector<JsEvent>& events, double now_s);

private:
  Config config_;
  DeviceStream stream_;
  JsEventParser parser_;
  std::vector<double> axes_;
  std::vector<bool> buttons_;
  ToggleLatch enable_toggle_;
  ToggleLatch orientation_toggle_;
  ToggleLatch mapping_toggle_;
  bool event_since_open_ = false;
  double last_event_s_ = 0.0;
  std::size_t events_ = 0;
};

class SbusSource : public InputSource
{
public:
  // Channel numbers are 1-based, as printed on transmitters; 0: not bound. Defaults: AETR
  // order (1 aileron = right x, 2 elevator = right y, 3 throttle = left y, 4 rudder = left x),
  // enable on channel 5, orientation mode on channel 6, no stick mapping switch.
  struct Config
  {
    DeviceStream::Config device{"/dev/ttyUSB0", ReopenBackoff::Config()};
    SbusDecoder::Config decoder;
    SbusCalibration calibration;
    std::array<int, kStickAxisCount> stick_channels{
        {4, 3, 1, 2}};  // left x, left y, right x, right y
    int enable_channel = 5;
    int orientation_mode_channel = 6;  // above the threshold: automatic
    int stick_mapping_channel = 0;     // above the threshold: tunnel
    double switch_threshold = 0.5;     // normalized; a 3-position switch reads -1 / 0 / +1
    // A frame with a bound channel beyond its calibration by more than this fraction of the
    // half range is invalid (dropped and counted): corrupted, not a full deflection.
    double calibration_margin = 0.1;
    InitialModes initial;
  };

  explicit SbusSource(const Config& config);

  void waitForData(int timeout_ms) const override;
  void update(double now_s) override;
  OperatorInput input() const override;
  LinkHealth health(double now_s) const override;
  std::vector<std::string> takeNotices() override;

  // The decoding and state part of update(), without the device.
  void applyBytes(const std::uint8_t* data, std::size_t size, double now_s);

private:
  bool switchOn(int channel) const;
  // Every bound channel within its calibration (see Config::calibration_margin).
  bool plausible(const SbusFrame& frame) const;

  Config config_;
  DeviceStream stream_;
  SbusDecoder decoder_;
  SbusFrame last_frame_;
  std::size_t out_of_calibration_frames_ = 0;
  bool frame_since_open_ = false;
  double last_frame_s_ = 0.0;
};

// Keyboard fallback: w/s right stick up/down, a/d right stick left/right, q/e left stick
// left/right (yaw), one step per key press (a terminal reports presses, not releases);
// space centres every stick; x toggles enable (and centres the sticks when it disables);
// o toggles the orientation mode; m toggles the stick mapping.
class KeyboardEmulator
{
public:
  explicit KeyboardEmulator(double step = 0.25, const InitialModes& initial = InitialModes());
  // Unknown keys are ignored.
  void press(char key);
  const OperatorInput& input() const
  {
    return input_;
  }

private:
  void nudge(StickAxis axis, double direction);

  double step_;
  OperatorInput input_;
};

class KeyboardSource : public InputSource
{
public:
  struct Config
  {
    int fd = 0;  // the terminal, normally stdin
    double step = 0.25;
    InitialModes initial;
  };

  // Puts the terminal in raw mode (no line buffering, no echo; Ctrl-C still works) and
  // restores it on destruction.
  explicit KeyboardSource(const Config& config);
  ~KeyboardSource() override;

  void waitForData(int timeout_ms) const override;
  void update(double now_s) override;
  OperatorInput input() const override;
  LinkHealth health(double now_s) const override;
  std::vector<std::string> takeNotices() override;

private:
  Config config_;
  KeyboardEmulator emulator_;
  struct SavedTerminal;
  std::unique_ptr<SavedTerminal> saved_terminal_;
  std::string error_;
  std::vector<std::string> notices_;
};

}  // namespace teleop
}  // namespace surface_teleop
