#!/usr/bin/env python3
"""Raw LCM datagrams for the command-security test (tests/lcm/command_security_test.sh), as an
attacker on the LAN sends them: every flood is bounded in count and time, and is sent only to the
address given (inside the test's network namespaces).

  lcm_raw.py replay FILE --channel C --to ADDR [--truncate N]   a recorded command (multicast or unicast)
  lcm_raw.py junk --channel C --to ADDR --count N --rate HZ     junk payloads (bounded count)
  lcm_raw.py fragments --channel C --to ADDR --count N --claim BYTES   first fragments claiming BYTES each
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


def main():
    p = argparse.ArgumentParser()
    p.add_argument("mode", choices=["replay", "junk", "fragments"])
    p.add_argument("file", nargs="?")
    p.add_argument("--channel", required=True)
    p.add_argument("--to", required=True)
    p.add_argument("--truncate", type=int, default=0)
    p.add_argument("--count", type=int, default=1)
    p.add_argument("--rate", type=float, default=1000.0)
    p.add_argument("--claim", type=int, default=1 << 28)
    a = p.parse_args()
    if a.count > 100000 or a.rate > 20000:
        sys.exit("a bounded flood: at most 100000 datagrams at 20 kHz")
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
