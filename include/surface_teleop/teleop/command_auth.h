// Authentication of the operator link (issue 11 part 1, doc/command_link.md): every command
// and every mission action carries a key id, a counter that only increases, and an
// HMAC-SHA256 (OpenSSL's libcrypto) over the key id, the counter, the channel and the content.
// The key is pre-shared in a file only its owner may read. The sender's counter is persisted
// (reserved in blocks) so that it keeps increasing across a restart of the sender.
// Thread safety: KeyRing is immutable after load; Signer and Verifier are not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace surface_teleop
{
namespace teleop
{
using Tag = std::array<std::uint8_t, 32>;
using Bytes = std::vector<std::uint8_t>;

// HMAC-SHA256 of `data` under `key` (RFC 2104 / RFC 4231), by libcrypto.
Tag hmacSha256(const Bytes& key, const Bytes& data);

// What a tag protects: the same bytes signed on another channel do not verify.
enum class Channel : std::uint8_t
{
  kCommand = 1,  // /teleop/command
  kAction = 2    // surface_controller/authenticated_action
};

// Little-endian encoding of the authenticated content, the same in C++ and in
// scripts/command_auth.py.
class ByteWriter
{
public:
  ByteWriter& u8(std::uint8_t v);
  ByteWriter& u32(std::uint32_t v);
  ByteWriter& u64(std::uint64_t v);
  ByteWriter& f64(double v);
  ByteWriter& bytes(const Bytes& v);  // length (u32) then the bytes
  const Bytes& data() const
  {
    return data_;
  }

private:
  Bytes data_;
};

// The content of one operator command (TeleopCommand without its authentication fields).
struct CommandContent
{
  std::uint32_t stamp_sec = 0;
  std::uint32_t stamp_nsec = 0;
  std::uint32_t sequence = 0;
  double v_tangential_2 = 0.0;
  double v_tangential_3 = 0.0;
  double yaw_rate = 0.0;
  std::uint8_t orientation_mode = 0;
  std::uint8_t stick_mapping = 0;
  bool enable = false;
};
Bytes encode(const CommandContent& command);

// The content of one mission action: which action, when, and its argument (the serialized
// SetSurface request for set_surface, empty otherwise).
struct ActionContent
{
  std::uint32_t stamp_sec = 0;
  std::uint32_t stamp_nsec = 0;
  std::uint8_t action = 0;
  Bytes argument;
};
Bytes encode(const ActionContent& action);

// The bytes a tag is computed over.
Bytes authenticatedBytes(Channel channel, std::uint32_t key_id, std::uint64_t counter,
                         const Bytes& content);

// Keys by id, from a key file: one "<key id> <secret in hex>" per line, '#' starts a comment.
// A secret has at least 32 bytes. The file must be a regular file that neither its group nor
// others may read or write (mode 0600 or 0400).
class KeyRing
{
public:
  // Returns false and the reason (naming the file) when the file is missing, readable by
  // others or malformed; the ring is then empty.
  bool load(const std::string& path, std::string* reason);
  bool has(std::uint32_t key_id) const
  {
    return keys_.count(key_id) != 0;
  }
  const Bytes* key(std::uint32_t key_id) const;
  std::size_t size() const
  {
    return keys_.size();
  }
  static constexpr std::size_t kMinKeyBytes = 32;

private:
  std::map<std::uint32_t, Bytes> keys_;
};

// A sender's counter, persisted in a state file: the file holds the first value not yet
// reserved; the sender reserves `block` values at a time (one write per block, not per
// command), so a crash skips at most a block but never reuses a value.
class PersistentCounter
{
public:
  static constexpr std::uint64_t kDefaultBlock = 1000;
  // Reads the state file (absent: starts at 1). False and the reason when it cannot be read
  // or written.
  bool open(const std::string& path, std::string* reason, std::uint64_t block = kDefaultBlock);
  // The next value; false when the reservation could not be persisted (the value is then not
  // used: sending it could repeat after a restart).
  bool next(std::uint64_t* value, std::string* reason);

private:
  bool reserve(std::string* reason);

  std::string path_;
  std::uint64_t block_ = kDefaultBlock;
  std::uint64_t next_ = 1;
  std::uint64_t reserved_end_ = 1;  // values below this are persisted as used
};

struct Signature
{
  std::uint32_t key_id = 0;
  std::uint64_t counter = 0;
  Tag tag{};
};

class Signer
{
public:
  // `key_id` must be in `keys`; the counter's state file is `counter_path`.
  bool open(const KeyRing& keys, std::uint32_t key_id, const std::string& counter_path,
            std::string* reason);
  // Signs `content` on `channel` with the next counter value.
  bool sign(Channel channel, const Bytes& content, Signature* signature, std::string* reason);

private:
  Bytes key_;
  std::uint32_t key_id_ = 0;
  PersistentCounter counter_;
};

enum class Refusal : std::uint8_t
{
  kNone = 0,
  kUnknownKey,
  kBadTag,
  kReplay  // counter not above the last one accepted from that key on that channel
};
const char* toString(Refusal refusal);

class Verifier
{
public:
  explicit Verifier(KeyRing keys) : keys_(std::move(keys)) {}

  // Checks `signature` over `content` on `channel`; an accepted message raises the counter
  // that the next one from that key on that channel must exceed. Each refusal is counted.
  Refusal verify(Channel channel, const Bytes& content, const Signature& signature);

  std::uint64_t refusedCount(Refusal refusal) const;

private:
  KeyRing keys_;
  std::map<std::pair<std::uint32_t, std::uint8_t>, std::uint64_t> last_counter_;
  std::map<Refusal, std::uint64_t> refused_;
};

}  // namespace teleop
}  // namespace surface_teleop
