"""LCM messages of the cdpr types as JSON, with a JSON schema Foxglove's plot panel reads.

Nothing here names a field: the message classes are those lcm-gen -p made from host/lcm/types of the
build (loaded by tools/lcm/lcm_log.py), and a message's JSON and its schema follow its __slots__ and decoded values, so a changed or
added field shows in Foxglove without a change here. Arrays stay arrays (`/CDPR_SIM_PLANT.tensions[0]`
in a plot), byte arrays become lowercase hex strings, strings stay strings; a NaN or an infinity
(a drive's length before the bus is up) becomes null, which JSON has and Foxglove plots as a gap.
"""
import math


def type_name(msg):
    return f"cdpr.{type(msg).__name__}"


def _value(v):
    if isinstance(v, map):  # lcm-gen's Python decodes boolean arrays as map objects
        v = list(v)
    if isinstance(v, (bytes, bytearray)):
        return v.hex()
    if isinstance(v, (list, tuple)):
        return [_value(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def to_json(msg):
    """The message as a dict of its fields, in their order. Maps (boolean arrays) are turned into
    lists once, on the message too, so a second read sees the same values."""
    out = {}
    for name in msg.__slots__:
        v = getattr(msg, name)
        if isinstance(v, map):
            v = list(v)
            setattr(msg, name, v)
        out[name] = _value(v)
    return out


def _schema_of(v):
    if isinstance(v, bool):
        return {"type": "boolean"}
    if isinstance(v, int):
        return {"type": "integer"}
    if isinstance(v, float):
        return {"type": "number"}
    if isinstance(v, str):
        return {"type": "string"}
    if isinstance(v, list):
        items = _schema_of(v[0]) if v else {}
        return {"type": "array", "items": items, "minItems": len(v), "maxItems": len(v)}
    return {}


def json_schema(msg):
    """A JSON schema (draft 2020-12) of the message's JSON, named after its LCM type."""
    j = to_json(msg)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": type_name(msg),
        "description": f"LCM {type_name(msg)} (host/lcm/types/{type(msg).__name__}.lcm): units in its comments",
        "type": "object",
        "properties": {k: _schema_of(v) for k, v in j.items()},
        "required": list(j.keys()),
    }
