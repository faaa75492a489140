"""lcm_log.py LOG --mcap OUT [--robot R]: an LCM log as an MCAP file for Foxglove.

Every LCM event becomes one message on the topic named as its channel (JSON, schema `cdpr.<type>`,
log time the event's), and the robot is drawn from the scene's channel (PLANT where the log has
one, else SETPOINT): one foxglove.SceneUpdate, FrameTransforms, /free and /tensions per such
message; events also as foxglove.Log (tools/foxglove/cdpr_foxglove/scene.py says what each shows).
The Foxglove SDK lives in the project's venv (tools/scripts/setup.sh): run under another Python,
this re-runs the same command with the venv's.
"""
import os
import sys

TOP = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def ensure_sdk():
    """Import the SDK, or re-run this command with the venv's Python, or say what is missing."""
    try:
        import foxglove  # noqa: F401
        return
    except ImportError:
        pass
    venv_python = os.path.join(TOP, ".venv", "bin", "python")
    if os.path.exists(venv_python) and os.path.realpath(sys.prefix) != os.path.realpath(os.path.join(TOP, ".venv")):
        os.execv(venv_python, [venv_python] + sys.argv)
    sys.exit(f"error: --mcap needs the Foxglove SDK (foxglove-sdk), installed into {TOP}/.venv by tools/scripts/setup.sh")


def export(path, out, robot_file, types, read_events, overwrite=False, controlled=None, tension_scale=None):
    """Write OUT from LOG; returns the messages per topic. Refuses an existing OUT (unless
    overwrite), a log with no scene channel, a robot whose cable count is not the log's; a refusal
    leaves no OUT behind."""
    sys.path.insert(0, os.path.join(TOP, "tools", "foxglove"))
    import foxglove
    from cdpr_foxglove.geometry import load_robot
    from cdpr_foxglove.publisher import Publisher, split_channel

    if os.path.exists(out) and not overwrite:
        raise ValueError(f"{out} exists (give --overwrite to replace it)")
    robot = load_robot(robot_file)
    kinds = {split_channel(channel)[1] for _, _, channel, _ in read_events(path)}
    scene_kind = "PLANT" if "PLANT" in kinds else ("SETPOINT" if "SETPOINT" in kinds else None)
    if scene_kind is None:
        raise ValueError(f"{path} has no PLANT or SETPOINT channel: nothing to draw the robot from")
    tmp = out + ".part"
    context = foxglove.Context()
    writer = foxglove.open_mcap(tmp, allow_overwrite=True, context=context)
    try:
        pub = Publisher(robot, context, controlled, tension_scale)
        pub.scene_kind = scene_kind
        for number, utime, channel, data in read_events(path):
            cls = types.get(data[:8])
            if cls is None:
                continue  # a type this build does not know
            try:
                msg = cls.decode(data)
            except Exception:
                raise ValueError(f"{path}: event {number} on {channel} does not decode as cdpr.{cls.__name__} "
                                 f"({len(data)} bytes): a corrupt log, or one of another build's types")
            ns = utime * 1000
            if pub.moves_scene(pub.message(channel, msg, ns)):
                pub.scene(ns)
        writer.close()
    except BaseException:
        writer.close()
        os.unlink(tmp)
        raise
    os.replace(tmp, out)
    return pub.counts
