"""The channels of one Foxglove context and what each LCM message becomes on them: the MCAP export
(tools/lcm/mcap_export.py) and the live bridge (bridge.py) both log through a Publisher, so a file
and a live view show the same topics with the same schemas.
"""
import json

import foxglove
from foxglove.channels import FrameTransformsChannel, LogChannel, SceneUpdateChannel

from . import lcm_json
from .scene import State, event_log

SCENE_KINDS = ("PLANT", "SETPOINT")  # what moves the scene; PLANT when there is one


def _schema(name, schema):
    return foxglove.Schema(name=name, encoding="jsonschema", data=json.dumps(schema).encode())


def _free_schema(names):
    """The free coordinates (named: e1, e2, ...) of the plant, the prediction and the goal."""
    by_name = {"type": "object", "properties": {n: {"type": "number"} for n in names}}
    return {"title": "cdpr.free_coordinates", "type": "object",
            "description": "the free coordinates (m, rad) by name: the plant's, the generator's prediction, the goal's",
            "properties": {"names": {"type": "array", "items": {"type": "string"}},
                           "plant": by_name, "predicted": by_name, "goal": by_name}}


_TENSIONS_SCHEMA = {
    "title": "cdpr.tensions", "type": "object",
    "description": "per cable (in the robot file's order) the plant's tension, the prediction (N), slack flags",
    "properties": {"cables": {"type": "array", "items": {"type": "string"}},
                   "plant": {"type": "array", "items": {"type": "number"}},
                   "predicted": {"type": "array", "items": {"type": "number"}},
                   "slack": {"type": "array", "items": {"type": "boolean"}},
                   "min": {"type": "number"}},
}


def split_channel(channel, prefix=None):
    """(prefix, kind) of an LCM channel name: CDPR_SIM_PLANT -> (CDPR_SIM_, PLANT)."""
    if prefix is not None:  # CDPR_ does not take CDPR_SIM_PLANT: a kind has no underscore
        kind = channel[len(prefix):]
        return (prefix, kind) if channel.startswith(prefix) and kind and "_" not in kind else (None, None)
    cut = channel.rfind("_")
    return (channel[:cut + 1], channel[cut + 1:]) if cut >= 0 else ("", channel)


class Publisher:
    """Turns LCM messages into Foxglove messages on channels of `context`.

    message(channel, msg, ns) logs the raw JSON topic and takes the message into the state;
    scene(ns) logs /scene, /tf, /free and /tensions from the state. The MCAP export calls scene()
    after every message of the scene's kind; the live bridge at its rate. `counts` holds the
    messages logged per topic."""

    def __init__(self, robot, context, controlled=None, tension_scale=None, prefix=None):
        self.context = context
        self.state = State(robot, controlled, tension_scale)
        self.prefix = prefix
        self.raw = {}
        self.counts = {}
        self.scene_kind = None  # PLANT once one is seen, else SETPOINT
        self.scene_channel = SceneUpdateChannel("/scene", context=context)
        self.tf_channel = FrameTransformsChannel("/tf", context=context)
        self.log_channel = LogChannel("/events", context=context)
        names = self.state.free_json()["names"]
        self.free_channel = foxglove.Channel("/free", schema=_schema("cdpr.free_coordinates", _free_schema(names)),
                                             message_encoding="json", context=context)
        self.tension_channel = foxglove.Channel("/tensions", schema=_schema("cdpr.tensions", _TENSIONS_SCHEMA),
                                                message_encoding="json", context=context)

    def _count(self, topic):
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def message(self, channel, msg, ns):
        """Log msg on its raw topic and remember it; returns its kind (PLANT, SETPOINT, ...)."""
        prefix, kind = split_channel(channel, self.prefix)
        if kind is None:
            return None
        if self.prefix is None and kind in SCENE_KINDS:
            self.prefix = prefix  # the first program seen; another prefix is another robot
        elif self.prefix is not None and prefix != self.prefix:
            return None
        ch = self.raw.get(channel)
        if ch is None:
            ch = foxglove.Channel(channel, schema=_schema(lcm_json.type_name(msg), lcm_json.json_schema(msg)),
                                  message_encoding="json", context=self.context)
            self.raw[channel] = ch
        ch.log(json.dumps(lcm_json.to_json(msg)).encode(), log_time=ns)
        self._count(channel)
        self.state.take(kind, msg)
        if kind == "EVENTS":
            self.log_channel.log(event_log(msg, ns), log_time=ns)
            self._count("/events")
        if kind == "PLANT":
            self.scene_kind = "PLANT"
        elif kind == "SETPOINT" and self.scene_kind is None:
            self.scene_kind = "SETPOINT"
        return kind

    def moves_scene(self, kind):
        return kind is not None and kind == self.scene_kind

    def scene(self, ns):
        update = self.state.scene(ns)
        if update is None:
            return False
        self.scene_channel.log(update, log_time=ns)
        self._count("/scene")
        tf = self.state.transforms(ns)
        if tf is not None:
            self.tf_channel.log(tf, log_time=ns)
            self._count("/tf")
        self.free_channel.log(json.dumps(self.state.free_json()).encode(), log_time=ns)
        self._count("/free")
        self.tension_channel.log(json.dumps(self.state.tensions_json()).encode(), log_time=ns)
        self._count("/tensions")
        return True
