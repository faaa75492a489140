#!/usr/bin/env python3
"""A Foxglove WebSocket client with no browser, as the viewer speaks the protocol
(subprotocol foxglove.sdk.v1, the SDK's name for the foxglove.websocket.v1 protocol; it offers both,
as the app does): it reads serverInfo and the advertised channels, subscribes,
and decodes what comes (protobuf with the FileDescriptorSet the server advertises, JSON as JSON).

  ws_client.py URL --topics T ... --seconds S [--stall S] [--out JSON]
Writes what it saw (per topic the count and the receive times, the first decoded scene's entity
ids, the advertised schemas); --stall S subscribes and then reads nothing for S seconds (a slow
viewer) before reading again. Bounded: every wait has a timeout.
"""
import argparse
import base64
import json
import socket
import struct
import sys
import time

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from websockets.exceptions import ConnectionClosed
from websockets.sync.client import connect

OP_MESSAGE_DATA = 0x01
PROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]


def protobuf_class(schema_name, schema_b64):
    fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(schema_b64))
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema_name))


def _colour(entity):
    prims = list(entity.lines) + list(entity.cubes) + list(entity.spheres)
    c = prims[0].color if prims else None
    return [c.r, c.g, c.b, c.a] if c else []


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("url")
    ap.add_argument("--topics", nargs="+", required=True)
    ap.add_argument("--seconds", type=float, required=True)
    ap.add_argument("--stall", type=float, default=0.0)
    ap.add_argument("--out")
    a = ap.parse_args()
    seen = {"server": None, "advertised": {}, "counts": {}, "times": {}, "first": {}, "last_scene": {}, "logs": []}
    deadline = time.monotonic() + 10.0
    sock = socket.socket()
    if a.stall:  # a slow viewer's small receive window: what it does not read backs up to the server
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    host, port = a.url.split("//")[1].split(":")
    sock.connect((host, int(port)))
    with connect(a.url, sock=sock, subprotocols=PROTOCOLS, open_timeout=10, max_size=None) as ws:
        if ws.subprotocol not in PROTOCOLS:
            sys.exit(f"the server chose subprotocol {ws.subprotocol}")
        channels = {}
        subscribed = {}
        # serverInfo, then advertisements until every wanted topic is there (the raw LCM topics
        # are advertised when their first message arrives).
        while len(subscribed) < len(a.topics):
            if time.monotonic() > deadline:
                sys.exit(f"not advertised within 10 s: {sorted(set(a.topics) - set(subscribed.values()))}")
            m = ws.recv(timeout=10)
            if isinstance(m, bytes):
                continue
            j = json.loads(m)
            if j["op"] == "serverInfo":
                seen["server"] = j["name"]
            elif j["op"] == "advertise":
                for c in j["channels"]:
                    channels[c["id"]] = c
                    seen["advertised"][c["topic"]] = [c["schemaName"], c["encoding"]]
                want = [c for c in j["channels"] if c["topic"] in a.topics and c["topic"] not in subscribed.values()]
                subs = []
                for c in want:
                    sid = len(subscribed) + 1
                    subscribed[sid] = c["topic"]
                    subs.append({"id": sid, "channelId": c["id"]})
                if subs:
                    ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
        classes = {}
        for sid, topic in subscribed.items():
            c = next(c for c in channels.values() if c["topic"] == topic)
            if c["encoding"] == "protobuf":
                classes[sid] = protobuf_class(c["schemaName"], c["schema"])
        if a.stall:
            time.sleep(a.stall)  # a slow viewer: the server's queue for it fills and drops
        t0 = time.monotonic()
        while time.monotonic() - t0 < a.seconds:
            try:
                m = ws.recv(timeout=max(0.01, a.seconds - (time.monotonic() - t0)))
            except TimeoutError:
                break
            except ConnectionClosed:  # the bridge went away (killed): what came before counts
                seen["closed"] = True
                break
            if not isinstance(m, bytes) or m[0] != OP_MESSAGE_DATA:
                continue
            sid, log_time = struct.unpack_from("<IQ", m, 1)
            topic = subscribed.get(sid)
            if topic is None:
                continue
            seen["counts"][topic] = seen["counts"].get(topic, 0) + 1
            seen["times"].setdefault(topic, []).append(time.monotonic() - t0)
            if sid in classes and topic == "/scene":  # the newest scene: ids and colours
                msg = classes[sid].FromString(m[13:])
                seen["last_scene"] = {e.id: [round(x, 3) for x in _colour(e)] for e in msg.entities}
            if sid in classes and topic == "/events":
                seen["logs"].append(classes[sid].FromString(m[13:]).name)
            if topic not in seen["first"]:
                payload = m[13:]
                if sid in classes:
                    msg = classes[sid].FromString(payload)
                    seen["first"][topic] = [e.id for e in msg.entities] if hasattr(msg, "entities") else str(msg)[:200]
                else:
                    seen["first"][topic] = json.loads(payload)
    text = json.dumps(seen)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
    else:
        print(text)


if __name__ == "__main__":
    main()
