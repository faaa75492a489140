"""The signatures of the cdpr programs' messages (host/auth/identity.hpp), checked as cdpr-command
checks them: a type that declares SIGNATURE_BYTES ends with int64 run, int64 sequence, int64 nonce
and a 64-byte Ed25519 signature over b"cdpr-signed-v1", the channel's length (one byte) and name,
and the encoding but its last 64 bytes. Python's cryptography (Debian python3-cryptography) verifies
it; no cryptography of our own.
"""
import re
import struct

DOMAIN = b"cdpr-signed-v1"
TRAILER = 3 * 8 + 64


def load_public_identity(text):
    """A controller's public key (32 bytes) from "ed25519:HEX", 64 hex digits, or a .pub file."""
    h = text[8:] if text.startswith("ed25519:") else text
    if not re.fullmatch(r"[0-9a-fA-F]{64}", h):
        with open(text) as f:
            words = next((l.split() for l in f if l.strip() and not l.startswith("#")), [])
        if len(words) != 3 or words[0] != "cdpr-controller" or words[1] != "ed25519":
            raise ValueError(f"{text}: not a controller's public identity (cdpr-controller ed25519 HEX)")
        h = words[2]
    return bytes.fromhex(h)


def is_signed(cls):
    return cls is not None and hasattr(cls, "SIGNATURE_BYTES")


def check(public_key, channel, data):
    """'signed', 'unsigned' or 'foreign' (does not verify under public_key), and the trailer
    (run, sequence, nonce)."""
    from cryptography.exceptions import InvalidSignature
    from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey
    if len(data) < 8 + TRAILER:
        return "foreign", (0, 0, 0)
    trailer = struct.unpack(">qqq", data[-TRAILER:-64])
    signature = data[-64:]
    if signature == bytes(64):
        return "unsigned", trailer
    name = channel.encode()[:255]
    message = DOMAIN + bytes([len(name)]) + name + data[:-64]
    try:
        Ed25519PublicKey.from_public_bytes(public_key).verify(signature, message)
        return "signed", trailer
    except InvalidSignature:
        return "foreign", trailer


class Tally:
    """Per channel: signed / unsigned / foreign counts, and runs and sequences out of order."""

    def __init__(self, public_key):
        self.key = public_key
        self.counts = {}
        self.last = {}
        self.reordered = 0

    def add(self, channel, data):
        verdict, (run, sequence, _) = check(self.key, channel, data)
        c = self.counts.setdefault(channel, {"signed": 0, "unsigned": 0, "foreign": 0})
        c[verdict] += 1
        if verdict == "signed":
            if run in self.last and sequence <= self.last[run]:
                self.reordered += 1  # a replay of this run's own message (or a reordered log)
            self.last[run] = max(sequence, self.last.get(run, 0))

    def lines(self):
        for channel, c in sorted(self.counts.items()):
            yield (f"{channel:24s} signatures: {c['signed']} signed by the controller, {c['unsigned']} unsigned, "
                   f"{c['foreign']} not signed by it")
        if self.reordered:
            yield f"{self.reordered} signed messages repeat an earlier sequence of their run (replayed)"
