#!/usr/bin/env python3
"""Raw LCM datagrams for the command-security test (tests/lcm/command_security_test.sh), as an
attacker on the LAN sends them: every flood is bounded in count and time, and is sent only to the
address given (inside the test's network namespaces).

  lcm_raw.py replay FILE --channel C --to ADDR [--truncate N]   a recorded command (multicast or unicast)
  lcm_raw.py junk --channel C --to ADDR --count N --rate HZ     junk payloads (bounded count)
  lcm_raw.py fragments --channel C --to ADDR --count N --claim BYTES   first fragments claiming BYTES each
  lcm_raw.py capture --channel C[,C2] --group G --port P --seconds S --out FILE   record whole datagrams
  lcm_raw.py replay-all FILE --to G --port P --every MS --seconds S    replay a capture again and again
  lcm_raw.py relay --group G --port P --to G2 --port2 P2 --channel C[,C2] --seconds S   copy datagrams across URLs
  lcm_raw.py random-nonces --channel C --to G --port P --rate HZ --seconds S   unsigned random NONCE messages
  lcm_raw.py forged-flood --channel C --sender HEX --group G --port P --rate HZ --seconds S   commands of a
      known sender with the controller's live nonce (heard on NONCE) and fresh counters, and a wrong MAC:
      the dearest bad datagram (each costs the controller its one MAC)
"""
import argparse
import socket
import struct
import sys
import time

PORT = 7667
SHORT = 0x4C433032  # "LC02"
LONG = 0x4C433033   # "LC03"


def sock(to):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    if int(to.split(".")[0]) >= 224:
        s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)  # one hop: the veth pair
    return s


def short(seq, channel, payload):
    return struct.pack(">II", SHORT, seq) + channel.encode() + b"\0" + payload


def listener(group, port):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("", port))
    s.setsockopt(socket.IPPROTO_IP, socket.IP_ADD_MEMBERSHIP, socket.inet_aton(group) + socket.inet_aton("0.0.0.0"))
    s.settimeout(0.05)
    return s


def channel_of(datagram):
    """The channel of a short LCM message ("LC02"), else None."""
    if len(datagram) < 9 or struct.unpack(">I", datagram[:4])[0] != SHORT:
        return None
    end = datagram.find(b"\0", 8)
    return datagram[8:end].decode("ascii", "replace") if end > 0 else None


def sender(to, port):
    s = sock(to)
    if int(to.split(".")[0]) >= 224:
        s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)  # this host only (ttl=0, as the programs)
        s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
    return s


def capture(a):
    channels = set(a.channel.split(","))
    s, kept, t0 = listener(a.group, a.port), [], time.monotonic()
    while time.monotonic() - t0 < a.seconds:
        try:
            d = s.recv(65536)
        except socket.timeout:
            continue
        if channel_of(d) in channels:
            kept.append(d)
    with open(a.out, "wb") as f:
        for d in kept:
            f.write(struct.pack(">I", len(d)) + d)
    print("captured %d datagrams on %s" % (len(kept), a.channel))


def read_capture(path):
    blob, at, out = open(path, "rb").read(), 0, []
    while at + 4 <= len(blob):
        n = struct.unpack(">I", blob[at:at + 4])[0]
        out.append(blob[at + 4:at + 4 + n])
        at += 4 + n
    return out


def replay_all(a):
    datagrams = read_capture(a.file)
    if not datagrams:
        sys.exit("nothing captured in " + a.file)
    s, t0, k = sender(a.to, a.port), time.monotonic(), 0
    while time.monotonic() - t0 < a.seconds:
        s.sendto(datagrams[k % len(datagrams)], (a.to, a.port))
        k += 1
        time.sleep(a.every / 1000.0)
    print("replayed %d datagrams" % k)


def relay(a):
    """Copies each datagram of the channels across; with --every MS also the last one again and again."""
    channels = set(a.channel.split(","))
    s, out, t0, k, last = listener(a.group, a.port), sender(a.to, a.port2), time.monotonic(), 0, None
    s.settimeout(a.every / 1000.0 if a.every > 0 else 0.05)
    while time.monotonic() - t0 < a.seconds:
        try:
            d = s.recv(65536)
            if channel_of(d) in channels:
                out.sendto(d, (a.to, a.port2))
                last, k = d, k + 1
        except socket.timeout:
            if last is not None and a.every > 0:
                out.sendto(last, (a.to, a.port2))
                k += 1
    print("relayed %d datagrams" % k)


def random_nonces(a):
    """nonce_t messages with random nonces, unsigned (all-zero signature), at a rate."""
    import os
    sys.path.insert(0, a.types)
    from cdpr import nonce_t
    s, t0, k = sender(a.to, a.port), time.monotonic(), 0
    while time.monotonic() - t0 < a.seconds:
        n = nonce_t()
        n.current = struct.unpack(">q", os.urandom(8))[0]
        n.previous = struct.unpack(">q", os.urandom(8))[0]
        n.authenticated = True
        n.identity = bytes(32)
        n.signature = bytes(64)
        s.sendto(short(k, a.channel, n.encode()), (a.to, a.port))
        k += 1
        time.sleep(1.0 / a.rate)
    print("sent %d fake nonces" % k)


def forged_flood(a):
    import os
    sys.path.insert(0, a.types)
    from cdpr import command_t, nonce_t
    prefix = a.channel[: a.channel.rfind("_") + 1] if "_" in a.channel else ""
    listen, out = listener(a.group, a.port), sender(a.group, a.port)
    listen.settimeout(0.001)
    nonce, k, t0, sent = 0, 0, time.monotonic(), 0
    c = command_t()
    c.command = command_t.RESET
    c.sender = struct.unpack(">q", bytes.fromhex(a.sender))[0]
    c.mac_length = 32
    c.law = c.shaper = ""
    while time.monotonic() - t0 < a.seconds:
        try:
            while True:
                d = listen.recv(65536)
                if channel_of(d) == prefix + "NONCE":
                    nonce = nonce_t.decode(d[d.find(b"\0", 8) + 1:]).current
        except (socket.timeout, BlockingIOError):
            pass
        if nonce == 0:
            continue
        for _ in range(50):  # a burst, then the clock
            c.nonce = nonce
            c.counter = time.time_ns()
            c.mac = os.urandom(32)
            out.sendto(short(k, a.channel, c.encode()), (a.group, a.port))
            k += 1
        sent += 50
        delay = t0 + sent / a.rate - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    print(k)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=["replay", "junk", "fragments", "capture", "replay-all", "relay", "random-nonces",
                                    "forged-flood"])
    p.add_argument("--sender", default="")
    p.add_argument("--group", default="239.255.76.67")
    p.add_argument("--port", type=int, default=PORT)
    p.add_argument("--port2", type=int, default=PORT)
    p.add_argument("--seconds", type=float, default=1.0)
    p.add_argument("--every", type=float, default=0.0)
    p.add_argument("--out")
    p.add_argument("--types", default="")
    p.add_argument("file", nargs="?")
    p.add_argument("--channel", default="")
    p.add_argument("--to", default="")
    p.add_argument("--truncate", type=int, default=0)
    p.add_argument("--count", type=int, default=1)
    p.add_argument("--rate", type=float, default=1000.0)
    p.add_argument("--claim", type=int, default=1 << 28)
    a = p.parse_args()
    if a.count > 100000 or a.rate > 20000 or a.seconds > 120:
        sys.exit("a bounded flood: at most 100000 datagrams at 20 kHz, 120 s")
    if a.mode in ("capture", "replay-all", "relay", "random-nonces", "forged-flood"):
        {"capture": capture, "replay-all": replay_all, "relay": relay, "random-nonces": random_nonces,
         "forged-flood": forged_flood}[a.mode](a)
        return
    s = sock(a.to)
    if a.mode == "replay":
        data = open(a.file, "rb").read()
        if a.truncate:
            data = data[: -a.truncate]
        s.sendto(short(4242, a.channel, data), (a.to, PORT))
        return
    if a.mode == "junk":
        t0 = time.monotonic()
        for k in range(a.count):
            payload = bytes((k * 7 + i) & 0xFF for i in range(48)) + b"\x1b[2J\n"
            s.sendto(short(k, a.channel, payload), (a.to, PORT))
            delay = t0 + (k + 1) / a.rate - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        print("sent %d junk datagrams in %.2f s" % (a.count, time.monotonic() - t0))
        return
    # First fragments, each from its own socket (source port) and sequence number, each claiming
    # a message of --claim bytes in --claim / 60000 fragments; only the first is ever sent.
    t0 = time.monotonic()
    body = b"\xaa" * 60000
    for k in range(a.count):
        frag = sock(a.to)
        nfrag = min(65535, (a.claim + len(body) - 1) // len(body))
        hdr = struct.pack(">IIIIHH", LONG, 1000 + k, a.claim, 0, 0, nfrag)
        frag.sendto(hdr + a.channel.encode() + b"\0" + body, (a.to, PORT))
        frag.close()
        time.sleep(0.005)
    print("sent %d first fragments claiming %d bytes each in %.2f s" % (a.count, a.claim, time.monotonic() - t0))


if __name__ == "__main__":
    main()
