"""The command link's authentication for Python senders (scripted operator, tests, tools).

The same protocol as include/surface_teleop/teleop/command_auth.h (doc/command_link.md):
HMAC-SHA256 (Python's hmac module) over a little-endian encoding of the channel, key id,
counter and content; keys from a file only its owner may read; the counter persisted in blocks.
"""
import hashlib
import hmac
import os
import secrets
import stat
import struct

PROTOCOL = b"surface_teleop/command_link/1"
CHANNEL_COMMAND = 1
CHANNEL_ACTION = 2
MIN_KEY_BYTES = 32
COUNTER_BLOCK = 1000
# Key ids created by `command_key ensure` and their users (doc/command_link.md).
DEFAULT_KEY_IDS = {1: "ground station / scripted operator", 2: "operator panel",
                   3: "cylinder detector", 4: "tests and tools"}


class AuthError(ValueError):
    pass


def _bytes_field(data):
    return struct.pack("<I", len(data)) + bytes(data)


def encode_command(msg):
    """The authenticated content of a surface_teleop/TeleopCommand."""
    return (struct.pack("<III", msg.header.stamp.secs, msg.header.stamp.nsecs, msg.sequence)
            + struct.pack("<ddd", msg.v_tangential_2, msg.v_tangential_3, msg.yaw_rate)
            + struct.pack("<BBB", msg.orientation_mode, msg.stick_mapping, 1 if msg.enable else 0))


def encode_action(req):
    """The authenticated content of a surface_teleop/AuthenticatedAction request."""
    return (struct.pack("<IIB", req.stamp.secs, req.stamp.nsecs, req.action)
            + _bytes_field(req.surface))


def authenticated_bytes(channel, key_id, counter, content):
    return (_bytes_field(PROTOCOL) + struct.pack("<BIQ", channel, key_id, counter)
            + _bytes_field(content))


def load_keys(path):
    """{key id: secret} from a key file; raises AuthError naming the file."""
    try:
        info = os.stat(path)
    except OSError as err:
        raise AuthError("key file %s: %s" % (path, err.strerror))
    if not stat.S_ISREG(info.st_mode):
        raise AuthError("key file %s is not a regular file" % path)
    if info.st_mode & 0o077:
        raise AuthError("key file %s is accessible to others (mode %o): chmod 600 it"
                        % (path, info.st_mode & 0o777))
    keys = {}
    with open(path) as f:
        for number, line in enumerate(f, 1):
            fields = line.split("#", 1)[0].split()
            if not fields:
                continue
            where = "key file %s line %d: " % (path, number)
            try:
                if len(fields) != 2 or not fields[0].isdigit():
                    raise ValueError
                key_id, secret = int(fields[0]), bytes.fromhex(fields[1])
            except ValueError:
                raise AuthError(where + 'expected "<key id> <secret in hex>"')
            if len(secret) < MIN_KEY_BYTES or key_id >= 2 ** 32 or key_id in keys:
                raise AuthError(where + "short secret, key id out of range or given twice")
            keys[key_id] = secret
    if not keys:
        raise AuthError("key file %s holds no key" % path)
    return keys


def create_key_file(path, key_ids=tuple(DEFAULT_KEY_IDS)):
    """A new key file (mode 0600, random secrets of 32 bytes); an existing one is kept."""
    if os.path.exists(path):
        load_keys(path)  # refuses a world-readable or malformed file loudly
        return False
    os.makedirs(os.path.dirname(os.path.abspath(path)), mode=0o700, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write("# surface_teleop command link keys (doc/command_link.md): <key id> <secret>\n")
        for key_id in key_ids:
            f.write("%d %s  # %s\n" % (key_id, secrets.token_hex(MIN_KEY_BYTES),
                                       DEFAULT_KEY_IDS.get(key_id, "")))
    return True


class PersistentCounter:
    """The sender's counter: the state file holds the first value not yet reserved."""

    def __init__(self, path, block=COUNTER_BLOCK):
        self.path, self.block = path, block
        self.next = 1
        try:
            with open(path) as f:
                text = f.read().strip()
            if not text.isdigit() or int(text) == 0:
                raise AuthError("counter file %s is malformed (expected one positive integer)"
                                % path)
            self.next = int(text)
        except FileNotFoundError:
            pass
        self.reserved_end = self.next
        self._reserve()

    def _reserve(self):
        end = self.next + self.block
        tmp = self.path + ".tmp"
        with open(tmp, "w") as f:
            f.write("%d\n" % end)
        os.replace(tmp, self.path)
        self.reserved_end = end

    def take(self):
        if self.next >= self.reserved_end:
            self._reserve()
        value = self.next
        self.next += 1
        return value


class Signer:
    """Signs TeleopCommand messages and AuthenticatedAction requests with one key."""

    def __init__(self, key_file, key_id, counter_file=None):
        keys = load_keys(key_file)
        if key_id not in keys:
            raise AuthError("key id %d is not in %s" % (key_id, key_file))
        self.key, self.key_id = keys[key_id], key_id
        self.counter = PersistentCounter(counter_file or "%s.%d.counter" % (key_file, key_id))

    def tag(self, channel, counter, content):
        return hmac.new(self.key, authenticated_bytes(channel, self.key_id, counter, content),
                        hashlib.sha256).digest()

    def sign_command(self, msg):
        msg.key_id = self.key_id
        msg.counter = self.counter.take()
        msg.tag = self.tag(CHANNEL_COMMAND, msg.counter, encode_command(msg))
        return msg

    def sign_action(self, req):
        req.key_id = self.key_id
        req.counter = self.counter.take()
        req.tag = self.tag(CHANNEL_ACTION, req.counter, encode_action(req))
        return req


def signer_from_params(get_param):
    """A Signer from the private parameters auth/* (None when auth/enabled is false); raises
    AuthError naming the parameter."""
    if not get_param("~auth/enabled", True):
        return None
    key_file = get_param("~auth/key_file", "")
    key_id = get_param("~auth/key_id", 0)
    if not key_file:
        raise AuthError("missing required parameter ~auth/key_file (or set ~auth/enabled false)")
    if not isinstance(key_id, int) or key_id < 1:
        raise AuthError("parameter ~auth/key_id must be a positive key id of %s" % key_file)
    try:
        return Signer(key_file, key_id, get_param("~auth/counter_file", None))
    except AuthError as err:
        raise AuthError("parameter ~auth/key_file: %s" % err)
