#include "surface_teleop/teleop/command_auth.h"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace surface_teleop
{
namespace teleop
{
namespace
{
// Domain separation: a tag of this protocol verifies nowhere else, and a future version's
// tags do not verify here.
const char kProtocol[] = "surface_teleop/command_link/1";

int hexValue(char c)
{
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

bool parseHex(const std::string& text, Bytes* out)
{
  if (text.size() % 2 != 0)
    return false;
  out->clear();
  for (std::size_t i = 0; i < text.size(); i += 2)
  {
    const int hi = hexValue(text[i]), lo = hexValue(text[i + 1]);
    if (hi < 0 || lo < 0)
      return false;
    out->push_back(static_cast<std::uint8_t>(hi * 16 + lo));
  }
  return true;
}
}  // namespace

Tag hmacSha256(const Bytes& key, const Bytes& data)
{
  Tag tag{};
  unsigned int length = 0;
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), data.data(), data.size(), tag.data(),
       &length);
  return tag;
}

ByteWriter& ByteWriter::u8(std::uint8_t v)
{
  data_.push_back(v);
  return *this;
}

ByteWriter& ByteWriter::u32(std::uint32_t v)
{
  for (int i = 0; i < 4; ++i)
    data_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  return *this;
}

ByteWriter& ByteWriter::u64(std::uint64_t v)
{
  for (int i = 0; i < 8; ++i)
    data_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  return *this;
}

ByteWriter& ByteWriter::f64(double v)
{
  std::uint64_t bits = 0;
  static_assert(sizeof(bits) == sizeof(v), "IEEE 754 binary64 expected");
  std::memcpy(&bits, &v, sizeof(bits));
  return u64(bits);
}

ByteWriter& ByteWriter::bytes(const Bytes& v)
{
  u32(static_cast<std::uint32_t>(v.size()));
  data_.insert(data_.end(), v.begin(), v.end());
  return *this;
}

Bytes encode(const CommandContent& c)
{
  ByteWriter w;
  w.u32(c.stamp_sec).u32(c.stamp_nsec).u32(c.sequence);
  w.f64(c.v_tangential_2).f64(c.v_tangential_3).f64(c.yaw_rate);
  w.u8(c.orientation_mode).u8(c.stick_mapping).u8(c.enable ? 1 : 0);
  return w.data();
}

Bytes encode(const ActionContent& a)
{
  ByteWriter w;
  w.u32(a.stamp_sec).u32(a.stamp_nsec).u8(a.action).bytes(a.argument);
  return w.data();
}

Bytes authenticatedBytes(Channel channel, std::uint32_t key_id, std::uint64_t counter,
                         const Bytes& content)
{
  ByteWriter w;
  w.bytes(Bytes(kProtocol, kProtocol + sizeof(kProtocol) - 1));
  w.u8(static_cast<std::uint8_t>(channel)).u32(key_id).u64(counter).bytes(content);
  return w.data();
}

bool KeyRing::load(const std::string& path, std::string* reason)
{
  keys_.clear();
  struct stat info;
  if (path.empty())
  {
    *reason = "no key file given";
    return false;
  }
  if (::stat(path.c_str(), &info) != 0)
  {
    *reason = "key file " + path + ": " + std::strerror(errno);
    return false;
  }
  if (!S_ISREG(info.st_mode))
  {
    *reason = "key file " + path + " is not a regular file";
    return false;
  }
  if ((info.st_mode & (S_IRWXG | S_IRWXO)) != 0)
  {
    std::ostringstream out;
    out << "key file " << path << " is accessible to others (mode " << std::oct
        << (info.st_mode & 0777) << "): chmod 600 it";
    *reason = out.str();
    return false;
  }
  std::ifstream in(path);
  if (!in)
  {
    *reason = "key file " + path + " cannot be read";
    return false;
  }
  std::string line;
  int number = 0;
  std::map<std::uint32_t, Bytes> keys;
  while (std::getline(in, line))
  {
    ++number;
    const std::string content = line.substr(0, line.find('#'));
    std::istringstream fields(content);
    std::string id_text, secret_text, extra;
    if (!(fields >> id_text))
      continue;
    const std::string where = "key file " + path + " line " + std::to_string(number) + ": ";
    char* end = nullptr;
    const unsigned long id = std::strtoul(id_text.c_str(), &end, 10);
    Bytes secret;
    if (*end != '\0' || id_text[0] == '-' || id > 0xFFFFFFFFul)
      *reason = where + "the key id must be an unsigned 32-bit integer";
    else if (!(fields >> secret_text) || (fields >> extra) || !parseHex(secret_text, &secret))
      *reason = where + "expected \"<key id> <secret in hex>\"";
    else if (secret.size() < kMinKeyBytes)
      *reason = where + "the secret has " + std::to_string(secret.size()) + " bytes, at least " +
                std::to_string(kMinKeyBytes) + " are needed";
    else if (keys.count(static_cast<std::uint32_t>(id)))
      *reason = where + "key id " + id_text + " given twice";
    else
    {
      keys[static_cast<std::uint32_t>(id)] = secret;
      continue;
    }
    return false;
  }
  if (keys.empty())
  {
    *reason = "key file " + path + " holds no key";
    return false;
  }
  keys_ = std::move(keys);
  return true;
}

const Bytes* KeyRing::key(std::uint32_t key_id) const
{
  const auto it = keys_.find(key_id);
  return it == keys_.end() ? nullptr : &it->second;
}

bool PersistentCounter::open(const std::string& path, std::string* reason, std::uint64_t block)
{
  path_ = path;
  block_ = block > 0 ? block : 1;
  next_ = 1;
  std::ifstream in(path);
  if (in)
  {
    std::string text;
    in >> text;
    char* end = nullptr;
    const unsigned long long value = std::strtoull(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || value == 0)
    {
      *reason = "counter file " + path + " is malformed (expected one positive integer)";
      return false;
    }
    next_ = value;
  }
  else if (errno != ENOENT)
  {
    *reason = "counter file " + path + ": " + std::strerror(errno);
    return false;
  }
  reserved_end_ = next_;
  return reserve(reason);
}

bool PersistentCounter::reserve(std::string* reason)
{
  // Written to a temporary file, then renamed: a crash leaves either the old or the new value.
  const std::uint64_t end = next_ + block_;
  const std::string tmp = path_ + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << end << "\n";
    out.flush();
    if (!out)
    {
      *reason = "counter file " + tmp + " cannot be written";
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path_.c_str()) != 0)
  {
    *reason = "counter file " + path_ + ": " + std::strerror(errno);
    return false;
  }
  reserved_end_ = end;
  return true;
}

bool PersistentCounter::next(std::uint64_t* value, std::string* reason)
{
  if (next_ >= reserved_end_ && !reserve(reason))
    return false;
  *value = next_++;
  return true;
}

bool Signer::open(const KeyRing& keys, std::uint32_t key_id, const std::string& counter_path,
                  std::string* reason)
{
  const Bytes* key = keys.key(key_id);
  if (!key)
  {
    *reason = "key id " + std::to_string(key_id) + " is not in the key file";
    return false;
  }
  key_ = *key;
  key_id_ = key_id;
  return counter_.open(counter_path, reason);
}

bool Signer::sign(Channel channel, const Bytes& content, Signature* signature, std::string* reason)
{
  std::uint64_t counter = 0;
  if (!counter_.next(&counter, reason))
    return false;
  signature->key_id = key_id_;
  signature->counter = counter;
  signature->tag = hmacSha256(key_, authenticatedBytes(channel, key_id_, counter, content));
  return true;
}

const char* toString(Refusal refusal)
{
  switch (refusal)
  {
    case Refusal::kNone:
      return "accepted";
    case Refusal::kUnknownKey:
      return "unknown key";
    case Refusal::kBadTag:
      return "bad tag";
    case Refusal::kReplay:
      return "counter not increasing (replay or reorder)";
  }
  return "?";
}

Refusal Verifier::verify(Channel channel, const Bytes& content, const Signature& signature)
{
  Refusal result = Refusal::kNone;
  const Bytes* key = keys_.key(signature.key_id);
  const auto slot = std::make_pair(signature.key_id, static_cast<std::uint8_t>(channel));
  if (!key)
    result = Refusal::kUnknownKey;
  else
  {
    const Tag expected =
        hmacSha256(*key, authenticatedBytes(channel, signature.key_id, signature.counter, content));
    // The tag is checked before the counter, so that a forged message cannot raise it.
    if (CRYPTO_memcmp(expected.data(), signature.tag.data(), expected.size()) != 0)
      result = Refusal::kBadTag;
    else if (signature.counter <= last_counter_[slot])
      result = Refusal::kReplay;
  }
  if (result == Refusal::kNone)
    last_counter_[slot] = signature.counter;
  else
    ++refused_[result];
  return result;
}

std::uint64_t Verifier::refusedCount(Refusal refusal) const
{
  const auto it = refused_.find(refusal);
  return it == refused_.end() ? 0 : it->second;
}

}  // namespace teleop
}  // namespace surface_teleop
