"""The robot as the C++ loader reads it, and where its cables run at a pose.

The robot comes from `cdpr check --robot FILE --json` (its `geometry` key): every format the
project's loader takes (YAML robot files, the authors' JSON), refused with the loader's own reason,
never a second parser that could read a file differently. The swivel pulley is the closed form of
design.md section 3 (paper eq. 1-2); tests/foxglove/geometry_test.py checks it against the C++
kinematics (`cdpr freq --json`: exit points, swivel and wrapped angles, lengths).
"""
import json
import math
import os
import subprocess
from dataclasses import dataclass, field


class RobotError(ValueError):
    """A robot file the loader refused, or a cdpr CLI that could not be run."""


@dataclass
class Cable:
    name: str
    d: tuple  # entry point D on the swivel axis, world frame (m)
    radius: float  # pulley radius r (m)
    x: tuple  # pulley frame, world coordinates; z is the swivel axis (cable arrives along +z)
    y: tuple
    z: tuple
    attachment: tuple  # P->A in the platform frame (m)


@dataclass
class Robot:
    name: str
    angles: str  # "xyz": R = Rx(e1) Ry(e2) Rz(e3); "zyx": R = Rz(e1) Ry(e2) Rx(e3) (model/rotation.hpp)
    mass: float
    gravity: tuple
    com: tuple
    cables: list = field(default_factory=list)

    @property
    def n(self):
        return len(self.cables)

    @property
    def weight(self):
        return self.mass * math.sqrt(sum(g * g for g in self.gravity))


def default_cdpr(top=None):
    """The build's `cdpr` CLI ($CDPR_CLI, else build/tools/cdpr of this checkout)."""
    env = os.environ.get("CDPR_CLI")
    if env:
        return env
    top = top or os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
    return os.path.join(top, "build", "tools", "cdpr")


def load_robot(path, cdpr=None):
    """The robot of FILE through `cdpr check --json`; RobotError with the loader's reason."""
    cdpr = cdpr or default_cdpr()
    if not os.path.exists(cdpr):
        raise RobotError(f"no cdpr CLI at {cdpr} (build first, or set CDPR_CLI)")
    run = subprocess.run([cdpr, "check", "--robot", path, "--json"], capture_output=True, text=True,
                         stdin=subprocess.DEVNULL, timeout=60)
    try:
        j = json.loads(run.stdout)
    except json.JSONDecodeError:
        raise RobotError(f"{path}: cdpr check gave no JSON (exit {run.returncode}): {run.stderr.strip()}")
    if run.returncode != 0 or j.get("status") != "ok":
        raise RobotError(j.get("error") or f"{path}: cdpr check exited {run.returncode}")
    if "geometry" not in j:
        raise RobotError(f"{cdpr} prints no geometry (an older build: rebuild)")
    return robot_from_json(j["name"], j["geometry"])


def robot_from_json(name, g):
    cables = [Cable(c["name"], tuple(c["d"]), float(c["radius"]), tuple(c["x"]), tuple(c["y"]),
                    tuple(c["z"]), tuple(c["attachment"])) for c in g["cables"]]
    return Robot(name, g["angles"], float(g["mass"]), tuple(g["gravity"]), tuple(g["com"]), cables)


# ---- small vector algebra (three components; no numpy needed in the bridge) -------------------------

def add(a, b):
    return tuple(p + q for p, q in zip(a, b))


def sub(a, b):
    return tuple(p - q for p, q in zip(a, b))


def scale(a, s):
    return tuple(p * s for p in a)


def dot(a, b):
    return sum(p * q for p, q in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def matmul(m, v):
    return tuple(dot(row, v) for row in m)


def _mat_mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def _rx(t):
    c, s = math.cos(t), math.sin(t)
    return ((1, 0, 0), (0, c, -s), (0, s, c))


def _ry(t):
    c, s = math.cos(t), math.sin(t)
    return ((c, 0, s), (0, 1, 0), (-s, 0, c))


def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return ((c, -s, 0), (s, c, 0), (0, 0, 1))


def rotation(angles, e):
    """R(e) of the robot's angle convention (lib/include/cdpr/model/rotation.hpp)."""
    if angles == "zyx":
        return _mat_mul(_mat_mul(_rz(e[0]), _ry(e[1])), _rx(e[2]))
    return _mat_mul(_mat_mul(_rx(e[0]), _ry(e[1])), _rz(e[2]))


def quaternion(r):
    """(x, y, z, w) of a rotation matrix (Shepperd's method: the largest diagonal term first)."""
    tr = r[0][0] + r[1][1] + r[2][2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return ((r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s, 0.25 * s)
    if r[0][0] > r[1][1] and r[0][0] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[0][0] - r[1][1] - r[2][2])
        return (0.25 * s, (r[0][1] + r[1][0]) / s, (r[0][2] + r[2][0]) / s, (r[2][1] - r[1][2]) / s)
    if r[1][1] > r[2][2]:
        s = 2.0 * math.sqrt(1.0 + r[1][1] - r[0][0] - r[2][2])
        return ((r[0][1] + r[1][0]) / s, 0.25 * s, (r[1][2] + r[2][1]) / s, (r[0][2] - r[2][0]) / s)
    s = 2.0 * math.sqrt(1.0 + r[2][2] - r[0][0] - r[1][1])
    return ((r[0][2] + r[2][0]) / s, (r[1][2] + r[2][1]) / s, 0.25 * s, (r[1][0] - r[0][1]) / s)


def rotate_by_quaternion(q, v):
    """v rotated by the unit quaternion q = (x, y, z, w): v + 2w (q x v) + 2 q x (q x v)."""
    qv = q[:3]
    t = scale(cross(qv, v), 2.0)
    return add(add(v, scale(t, q[3])), cross(qv, t))


# ---- the swivel pulley, design.md section 3 (paper eq. 1-2) -----------------------------------------

@dataclass
class CableRun:
    a: tuple  # attachment A, world (m)
    b: tuple  # exit point B on the pulley (m)
    centre: tuple  # pulley centre C = D + r u
    u: tuple  # in the pulley's plane, away from the swivel axis
    z: tuple  # the swivel axis (the pulley's plane is spanned by u and z)
    sigma: float  # swivel angle (rad, eq. 1)
    psi: float  # pi - psi is the wrapped arc (rad); psi < 0 is a wrap beyond pi, legal
    length: float  # |A - B| + r (pi - psi): the unstretched length the winch pays out (m)


def attachment_world(robot, pose, i):
    r = rotation(robot.angles, pose[3:6])
    return add(tuple(pose[0:3]), matmul(r, robot.cables[i].attachment))


def cable_run(robot, pose, i):
    """How cable i runs at the pose: sigma = atan2(y.rho, x.rho); u = cos s x + sin s y;
    s = u.rho; q = (z.rho)/s; psi = 2 atan(q + sqrt(1 - 2r/s + q^2)); n = cos psi u + sin psi z;
    b = d + r(u + n); l = |a - b| + r(pi - psi), with rho = a - d."""
    c = robot.cables[i]
    a = attachment_world(robot, pose, i)
    rho = sub(a, c.d)
    sigma = math.atan2(dot(c.y, rho), dot(c.x, rho))
    u = add(scale(c.x, math.cos(sigma)), scale(c.y, math.sin(sigma)))
    s = dot(u, rho)
    q = dot(c.z, rho) / s
    root = 1.0 - 2.0 * c.radius / s + q * q
    if s <= 0.0 or root < 0.0:
        raise ValueError(f"cable {c.name}: the attachment is inside its pulley at this pose")
    psi = 2.0 * math.atan(q + math.sqrt(root))
    n = add(scale(u, math.cos(psi)), scale(c.z, math.sin(psi)))
    b = add(c.d, scale(add(u, n), c.radius))
    length = norm(sub(a, b)) + c.radius * (math.pi - psi)
    return CableRun(a, b, add(c.d, scale(u, c.radius)), u, c.z, sigma, psi, length)


def wrap_points(run, radius, segments=12):
    """Points on the wrapped arc, from D (direction -u from the centre) to B (direction n):
    C + r (cos t u + sin t z) for t from pi down to psi."""
    out = []
    for k in range(segments + 1):
        t = math.pi + (run.psi - math.pi) * k / segments
        out.append(add(run.centre, add(scale(run.u, radius * math.cos(t)), scale(run.z, radius * math.sin(t)))))
    return out


def wheel_points(run, radius, segments=24):
    """The pulley wheel: a circle of radius r about C in the plane of u and z."""
    return [add(run.centre, add(scale(run.u, radius * math.cos(2 * math.pi * k / segments)),
                                scale(run.z, radius * math.sin(2 * math.pi * k / segments))))
            for k in range(segments)]


def platform_box(robot):
    """The platform as a box in its own frame: the bounding box of P, the centre of mass and the
    attachments (centre, size); at least 1 cm thick on every axis so a flat one shows."""
    pts = [(0.0, 0.0, 0.0), tuple(robot.com)] + [tuple(c.attachment) for c in robot.cables]
    lo = [min(p[k] for p in pts) for k in range(3)]
    hi = [max(p[k] for p in pts) for k in range(3)]
    size = tuple(max(h - l, 0.01) for l, h in zip(lo, hi))
    centre = tuple(0.5 * (l + h) for l, h in zip(lo, hi))
    return centre, size


def frame_outline(robot, post=1.0):
    """The frame as lines: the ring through the pulleys' entry points (in order of their angle about
    their centroid, seen from above) and a post from each down by `post` m (drawn, not measured:
    the robot file knows the pulleys, not the structure). Returns a list of (p, q) segments."""
    ds = [c.d for c in robot.cables]
    cx = sum(d[0] for d in ds) / len(ds)
    cy = sum(d[1] for d in ds) / len(ds)
    ring = sorted(ds, key=lambda d: math.atan2(d[1] - cy, d[0] - cx))
    segments = [(ring[k], ring[(k + 1) % len(ring)]) for k in range(len(ring))] if len(ring) > 2 else [(ring[0], ring[1])]
    segments += [(d, (d[0], d[1], d[2] - post)) for d in ds]
    return segments
