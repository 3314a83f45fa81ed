#include "surface_teleop/teleop/js_event_parser.h"

#include <cstring>

namespace surface_teleop
{
namespace teleop
{
namespace
{
constexpr std::uint8_t kKnownTypeBits =
    JsEvent::kTypeButton | JsEvent::kTypeAxis | JsEvent::kTypeInit;

JsEvent decodeRecord(const std::uint8_t* record)
{
  JsEvent event;
  std::memcpy(&event.time_ms, record, sizeof(event.time_ms));
  std::memcpy(&event.value, record + 4, sizeof(event.value));
  event.type = record[6];
  event.number = record[7];
  return event;
}

bool isValid(const JsEvent& event)
{
  if ((event.type & ~kKnownTypeBits) != 0 || !(event.isButton() || event.isAxis()))
  {
    return false;
  }
  return !event.isButton() || event.value == 0 || event.value == 1;
}
}  // namespace

std::array<std::uint8_t, JsEvent::kRecordSize> encodeJsEvent(const JsEvent& event)
{
  std::array<std::uint8_t, JsEvent::kRecordSize> record{};
  std::memcpy(record.data(), &event.time_ms, sizeof(event.time_ms));
  std::memcpy(record.data() + 4, &event.value, sizeof(event.value));
  record[6] = event.type;
  record[7] = event.number;
  return record;
}

void JsEventParser::feed(const std::uint8_t* data, std::size_t size, std::vector<JsEvent>* events)
{
  pending_.insert(pending_.end(), data, data + size);
  std::size_t pos = 0;
  while (pending_.size() - pos >= JsEvent::kRecordSize)
  {
    const JsEvent event = decodeRecord(&pending_[pos]);
    const bool valid = isValid(event);
    if (searching_ && !(valid && plausible(event)))
    {
      ++pos;  // not a record boundary: try the next byte
      continue;
    }
    pos += JsEvent::kRecordSize;
    if (!valid)
    {
      ++rejected_records_;
      if (++invalid_run_ >= kResyncAfterInvalidRecords)
      {
        searching_ = true;
        ++resyncs_;
      }
      continue;
    }
    searching_ = false;
    invalid_run_ = 0;
    has_time_ = true;
    last_time_ms_ = event.time_ms;
    events->push_back(event);
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(pos));
}

bool JsEventParser::plausible(const JsEvent& event) const
{
  // The kernel's time is in ms and wraps at 2^32: compare modulo.
  const std::uint32_t ahead = event.time_ms - last_time_ms_;
  const std::uint32_t behind = last_time_ms_ - event.time_ms;
  return !has_time_ || ahead <= kResyncMaxTimeJumpMs || behind <= kResyncMaxTimeJumpMs;
}

void JsEventParser::reset()
{
  pending_.clear();
  searching_ = false;
  invalid_run_ = 0;
  has_time_ = false;
}

}  // namespace teleop
}  // namespace surface_teleop
