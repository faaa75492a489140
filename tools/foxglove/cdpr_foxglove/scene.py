"""What Foxglove is shown of the robot, from its LCM channels: one place for the file (MCAP) and the
live bridge, so both show the same.

Topics (every one with a schema Foxglove knows without set-up):
  <CHANNEL>   each LCM channel as it is (`CDPR_SIM_PLANT`, ...), JSON with the schema `cdpr.<type>`
  /scene      foxglove.SceneUpdate: the frame, the pulleys (each wheel at its swivel angle), each
              cable from its pulley's entry point round the wrapped arc and from the exit point B to
              its attachment, coloured by tension (slack red); the platform at the measured (plant)
              pose and, translucent, at the generator's predicted pose; the goal
  /tf         foxglove.FrameTransforms: world -> platform, platform_predicted, goal
  /free       JSON: the free coordinates of the plant, as predicted, and their goal, by name
  /tensions   JSON: per cable the plant's tension, the prediction, slack flags, the minimum
  /events     foxglove.Log: every controller and program event, its level from its code
The scene follows the PLANT channel where there is one (cdpr-sim), else the SETPOINT channel (the
winch PC has no measured pose: the platform is then drawn at the generator's pose, named so).
"""
import math

from foxglove.messages import (Color, CubePrimitive, FrameTransform, FrameTransforms, KeyValuePair,
                               LinePrimitive, LinePrimitiveLineType, Log, LogLevel, Point3, Pose,
                               Quaternion, SceneEntity, SceneEntityDeletion, SceneEntityDeletionType,
                               SceneUpdate, SpherePrimitive, TextPrimitive,
                               Timestamp, Vector3)

from . import geometry as g

COORDINATES = ["x", "y", "z", "e1", "e2", "e3"]
# The controlled coordinates by default (lib/src/kinematics/coordinate_split.cpp,
# default_controlled_split): x z for two cables, else the first n of x y z e3 e2.
_DEFAULT_CONTROLLED_TWO = [0, 2]
_DEFAULT_CONTROLLED_MORE = [0, 1, 2, 5, 4]

SLACK = (1.0, 0.0, 0.0)  # red: slack is the one thing red means here
UNKNOWN = (0.6, 0.6, 0.6)  # no tension known (the winch PC streams none)
# Taut: blue (low) -> green -> yellow (at or above the scale), never red.
_RAMP = [(0.0, (0.15, 0.35, 1.0)), (0.5, (0.1, 0.8, 0.3)), (1.0, (1.0, 0.85, 0.0))]


def free_coordinates(n, controlled=None):
    """Indices of the free coordinates: those not controlled (by name, or the default for n)."""
    if controlled:
        held = [COORDINATES.index(c) for c in controlled]
    else:
        held = (_DEFAULT_CONTROLLED_TWO if n == 2 else _DEFAULT_CONTROLLED_MORE)[:n]
    return [k for k in range(6) if k not in held]


def tension_colour(tension, slack, scale):
    """The cable's colour: red when slack (or not pulling), else the ramp at tension / scale."""
    if tension is None:
        return UNKNOWN
    if slack or tension <= 0.0:
        return SLACK
    f = min(max(tension / scale, 0.0), 1.0)
    for (f0, c0), (f1, c1) in zip(_RAMP, _RAMP[1:]):
        if f <= f1:
            w = (f - f0) / (f1 - f0)
            return tuple(a + w * (b - a) for a, b in zip(c0, c1))
    return _RAMP[-1][1]


def _colour(rgb, alpha=1.0):
    return Color(r=rgb[0], g=rgb[1], b=rgb[2], a=alpha)


def _point(p):
    return Point3(x=p[0], y=p[1], z=p[2])


def _pose(position, q=(0.0, 0.0, 0.0, 1.0)):
    return Pose(position=Vector3(x=position[0], y=position[1], z=position[2]),
                orientation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]))


def stamp(ns):
    return Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)


class State:
    """The newest message of each kind, and what the scene is drawn from."""

    def __init__(self, robot, controlled=None, tension_scale=None):
        self.robot = robot
        self.free = free_coordinates(robot.n, controlled)
        self.scale = tension_scale or robot.weight
        self.setpoint = None
        self.plant = None
        self.modal = None
        self.goal = None  # the goal equilibrium of the newest accepted (or started) plan
        self.planned = None
        self.box_centre, self.box_size = g.platform_box(robot)

    def take(self, kind, msg):
        """Remember msg (kind: the channel's suffix, SETPOINT, PLANT, PLAN, ...). Refuses a message
        whose cable count is not the robot's: the scene would draw the wrong robot."""
        n = getattr(msg, "n", None)
        if kind in ("SETPOINT", "PLANT", "PLAN") and n is not None and n != self.robot.n:
            raise ValueError(f"{kind} has {n} cables, the robot file {self.robot.n}: "
                             f"give the robot file the program runs (--robot)")
        pose = msg.goal if kind == "PLAN" else getattr(msg, "pose", None)
        if kind in ("SETPOINT", "PLANT", "PLAN") and not all(math.isfinite(v) for v in pose):
            raise ValueError(f"{kind} at {msg.utime} us has a pose that is not a number: {list(pose)}")
        if kind == "SETPOINT":
            self.setpoint = msg
        elif kind == "PLANT":
            self.plant = msg
        elif kind == "MODAL":
            self.modal = msg
        elif kind == "PLAN":
            self.planned = list(msg.goal)
            if msg.status == 0:
                self.goal = self.planned
        elif kind == "EVENTS" and msg.code == _MOVE_STARTED and self.planned is not None:
            self.goal = self.planned  # a forced move flies a plan its check refused

    # -- the poses -------------------------------------------------------------------------------
    def predicted_pose(self):
        """The generator's pose, once the controller holds or moves (state >= 2: before, during
        bring-up, the setpoint's pose is not yet the robot's and reads zero)."""
        if self.setpoint is not None and self.setpoint.state >= 2:
            return list(self.setpoint.pose)
        return None

    def measured_pose(self):
        """The plant's pose, else (winch PC) the generator's: (pose, True when measured)."""
        if self.plant is not None:
            return list(self.plant.pose), True
        return self.predicted_pose(), False

    def predicted_tensions(self):
        """The tensions the controller predicts: the setpoint's where it streams them (nonzero),
        else the model's static equilibrium at the setpoint (MODAL, 10 Hz), else None."""
        n = self.robot.n
        if self.predicted_pose() is None:
            return None
        if any(self.setpoint.tensions[i] != 0.0 for i in range(n)):
            return [self.setpoint.tensions[i] for i in range(n)]
        if self.modal is not None and self.modal.status == 0:
            return [self.modal.tensions[i] for i in range(n)]
        return None

    def tensions(self):
        """Per cable (tension or None, slack): the plant's where there is one, else the prediction."""
        n = self.robot.n
        if self.plant is not None:
            slack = list(self.plant.slack)
            return [(self.plant.tensions[i], bool(slack[i])) for i in range(n)]
        predicted = self.predicted_tensions()
        if predicted is not None:
            return [(t, False) for t in predicted]
        return [(None, False)] * n

    # -- the messages ----------------------------------------------------------------------------
    def scene(self, ns):
        """The SceneUpdate at time ns: the whole scene, after a deletion of everything before it, so
        that what a message does not hold (a prediction that ended) is not left drawn."""
        pose, measured = self.measured_pose()
        t = stamp(ns)
        clear = [SceneEntityDeletion(timestamp=t, type=SceneEntityDeletionType.All)]
        entities = [self._frame_entity(t)]
        if pose is None:  # the frame only, until the controller has a pose
            return SceneUpdate(deletions=clear, entities=entities)
        tensions = self.tensions()
        for i in range(self.robot.n):
            entities += self._cable_entities(t, pose, i, tensions[i])
        entities.append(self._platform_entity(t, "platform", pose, (0.35, 0.45, 0.6), 1.0,
                                              "measured (plant)" if measured else "generator (no plant)"))
        predicted = self.predicted_pose()
        if measured and predicted is not None:
            entities.append(self._platform_entity(t, "platform_predicted", predicted,
                                                  (1.0, 0.55, 0.1), 0.3, "predicted (generator)"))
        if self.goal is not None:
            entities.append(self._goal_entity(t, self.goal))
        return SceneUpdate(deletions=clear, entities=entities)

    def transforms(self, ns):
        t = stamp(ns)
        out = []
        pose, _ = self.measured_pose()
        frames = [("platform", pose)]
        if self.plant is not None and self.predicted_pose() is not None:
            frames.append(("platform_predicted", self.predicted_pose()))
        if self.goal is not None:
            frames.append(("goal", self.goal))
        for child, p in frames:
            if p is None:
                continue
            q = g.quaternion(g.rotation(self.robot.angles, p[3:6]))
            out.append(FrameTransform(timestamp=t, parent_frame_id="world", child_frame_id=child,
                                      translation=Vector3(x=p[0], y=p[1], z=p[2]),
                                      rotation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])))
        return FrameTransforms(transforms=out) if out else None

    def free_json(self):
        """The free coordinates by name: plant (measured), predicted (generator), goal."""
        def pick(p):
            return {COORDINATES[k]: p[k] for k in self.free} if p is not None else {}
        return {"names": [COORDINATES[k] for k in self.free],
                "plant": pick(list(self.plant.pose) if self.plant is not None else None),
                "predicted": pick(self.predicted_pose()),
                "goal": pick(self.goal)}

    def tensions_json(self):
        n = self.robot.n
        plant = [self.plant.tensions[i] for i in range(n)] if self.plant is not None else []
        slack = [bool(s) for s in list(self.plant.slack)[:n]] if self.plant is not None else []
        predicted = self.predicted_tensions() or []
        measured = plant or predicted
        return {"cables": [c.name for c in self.robot.cables], "plant": plant, "predicted": predicted,
                "slack": slack, "min": min(measured) if measured else 0.0}

    # -- entities --------------------------------------------------------------------------------
    def _frame_entity(self, t):
        pts = []
        for p, q in g.frame_outline(self.robot):
            pts += [_point(p), _point(q)]
        spheres = [SpherePrimitive(pose=_pose(c.d), size=Vector3(x=0.03, y=0.03, z=0.03),
                                   color=_colour((0.3, 0.3, 0.3))) for c in self.robot.cables]
        return SceneEntity(timestamp=t, frame_id="world", id="frame", spheres=spheres,
                           lines=[LinePrimitive(type=LinePrimitiveLineType.LineList, thickness=0.01,
                                                points=pts, color=_colour((0.45, 0.45, 0.45)))])

    def _cable_entities(self, t, pose, i, tension):
        c = self.robot.cables[i]
        run = g.cable_run(self.robot, pose, i)
        value, slack = tension
        rgb = tension_colour(value, slack, self.scale)
        wheel = g.wheel_points(run, c.radius)
        path = g.wrap_points(run, c.radius) + [run.a]
        label = f"{c.name}: " + ("?" if value is None else ("slack" if slack or value <= 0 else f"{value:.1f} N"))
        mid = g.scale(g.add(run.b, run.a), 0.5)
        meta = [KeyValuePair(key="cable", value=c.name),
                KeyValuePair(key="tension_N", value="" if value is None else repr(float(value))),
                KeyValuePair(key="slack", value=str(bool(slack)).lower())]
        return [
            SceneEntity(timestamp=t, frame_id="world", id=f"pulley/{c.name}", lines=[
                LinePrimitive(type=LinePrimitiveLineType.LineLoop, thickness=0.006,
                              points=[_point(p) for p in wheel], color=_colour((0.2, 0.2, 0.2)))]),
            SceneEntity(timestamp=t, frame_id="world", id=f"cable/{c.name}", metadata=meta, lines=[
                LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=4.0, scale_invariant=True,
                              points=[_point(p) for p in path], color=_colour(rgb))],
                texts=[TextPrimitive(pose=_pose(mid), billboard=True, font_size=14.0, scale_invariant=True,
                                     color=_colour(rgb), text=label)]),
        ]

    def _platform_entity(self, t, name, pose, rgb, alpha, label):
        r = g.rotation(self.robot.angles, pose[3:6])
        q = g.quaternion(r)
        centre = g.add(tuple(pose[0:3]), g.matmul(r, self.box_centre))
        attachments = [SpherePrimitive(pose=_pose(g.attachment_world(self.robot, pose, i)),
                                       size=Vector3(x=0.025, y=0.025, z=0.025), color=_colour((0.1, 0.1, 0.1), alpha))
                       for i in range(self.robot.n)]
        size = Vector3(x=self.box_size[0], y=self.box_size[1], z=self.box_size[2])
        return SceneEntity(timestamp=t, frame_id="world", id=name,
                           metadata=[KeyValuePair(key="pose", value=" ".join(repr(float(v)) for v in pose)),
                                     KeyValuePair(key="what", value=label)],
                           cubes=[CubePrimitive(pose=_pose(centre, q), size=size, color=_colour(rgb, alpha))],
                           spheres=attachments)

    def _goal_entity(self, t, goal):
        """The goal: the platform's box as green edges at the goal pose."""
        r = g.rotation(self.robot.angles, goal[3:6])
        half = [s / 2 for s in self.box_size]
        corners = []
        for k in range(8):
            local = tuple(self.box_centre[j] + (half[j] if (k >> j) & 1 else -half[j]) for j in range(3))
            corners.append(g.add(tuple(goal[0:3]), g.matmul(r, local)))
        edges = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
        pts = []
        for a, b in edges:
            pts += [_point(corners[a]), _point(corners[b])]
        return SceneEntity(timestamp=t, frame_id="world", id="goal",
                           metadata=[KeyValuePair(key="pose", value=" ".join(repr(float(v)) for v in goal))],
                           lines=[LinePrimitive(type=LinePrimitiveLineType.LineList, thickness=3.0,
                                                scale_invariant=True, points=pts, color=_colour((0.1, 0.75, 0.2)))])


# Event codes (lib/include/cdpr/control/event.hpp; 100, 101: the program's) and their log level.
_MOVE_STARTED = 4
_ERROR_CODES = {3}  # fault
_WARNING_CODES = {5, 8, 9, 10, 13, 100}  # refused, aborted, stop, quick stop, command refused


def event_log(msg, ns):
    """An event_t as a foxglove.Log (its name in `name`, its sentence in `message`)."""
    level = LogLevel.Error if msg.code in _ERROR_CODES else (
        LogLevel.Warning if msg.code in _WARNING_CODES else LogLevel.Info)
    return Log(timestamp=stamp(ns), level=level, message=msg.text or msg.name, name=msg.name, file="", line=0)
