// Parser for the Linux joystick API byte stream (/dev/input/jsN, linux/joystick.h): 8-byte
// records { u32 time_ms, s16 value, u8 type, u8 number } in host byte order, as the kernel
// writes them. The layout is restated here (not included from linux/joystick.h) so the
// parser, its tests and the FIFO stand-in used by the rostests share one definition.
// Not thread-safe: one parser per device stream.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace surface_teleop
{
namespace teleop
{
struct JsEvent
{
  static constexpr std::size_t kRecordSize = 8;
  static constexpr std::uint8_t kTypeButton = 0x01;
  static constexpr std::uint8_t kTypeAxis = 0x02;
  // Set on the synthetic events the kernel sends right after open, one per axis and button,
  // so that a reader learns the current state without waiting for a change.
  static constexpr std::uint8_t kTypeInit = 0x80;
  static constexpr std::int16_t kAxisMax = 32767;

  std::uint32_t time_ms = 0;
  std::int16_t value = 0;
  std::uint8_t type = 0;
  std::uint8_t number = 0;

  bool isInit() const
  {
    return (type & kTypeInit) != 0;
  }
  bool isButton() const
  {
    return (type & ~kTypeInit) == kTypeButton;
  }
  bool isAxis() const
  {
    return (type & ~kTypeInit) == kTypeAxis;
  }
};

// The 8 bytes the kernel would write for `event`.
std::array<std::uint8_t, JsEvent::kRecordSize> encodeJsEvent(const JsEvent& event);

class JsEventParser
{
public:
  // After this many invalid records in a row the stream is taken as out of step (stray or lost
  // bytes: the js stream has no framing) and the parser searches byte by byte for the next
  // record that is valid and whose time is within kResyncMaxTimeJumpMs of the last good one.
  static constexpr std::size_t kResyncAfterInvalidRecords = 4;
  static constexpr std::uint32_t kResyncMaxTimeJumpMs = 60000;

  // Appends to `events` every complete record in `data` (plus any bytes kept from the previous
  // call) that is structurally valid: type is BUTTON or AXIS, optionally with INIT, and a
  // button value is 0 or 1. Invalid records are dropped and counted, never guessed at.
  void feed(const std::uint8_t* data, std::size_t size, std::vector<JsEvent>* events);

  // Forgets the bytes kept and the search; call when the device is reopened so that bytes of
  // the old stream never join the new one.
  void reset();

  std::size_t rejectedRecords() const
  {
    return rejected_records_;
  }
  // Times the stream was found out of step (each followed by a search).
  std::size_t resyncs() const
  {
    return resyncs_;
  }
  // True while searching for the record boundary: nothing is understood meanwhile.
  bool searching() const
  {
    return searching_;
  }

private:
  bool plausible(const JsEvent& event) const;

  std::vector<std::uint8_t> pending_;
  std::size_t rejected_records_ = 0;
  std::size_t invalid_run_ = 0;
  std::size_t resyncs_ = 0;
  bool searching_ = false;
  bool has_time_ = false;
  std::uint32_t last_time_ms_ = 0;
};

}  // namespace teleop
}  // namespace surface_teleop
