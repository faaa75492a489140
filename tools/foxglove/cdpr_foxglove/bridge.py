"""cdpr-foxglove: the robot live in Foxglove, a WebSocket server fed from the program's LCM channels.

  cdpr-foxglove --robot R [--prefix CDPR_SIM_|CDPR_] [--port 8765] [--rate 30] [--lcm-url URL]

Its own process, a listener like lcm-spy: the controller publishes its telemetry from a thread of its
own over UDP multicast whether anyone listens or not, so the bridge starting, stopping or being
killed changes nothing there. The scene is published at --rate Hz of the wall clock from the newest
state (older states are dropped, never queued), every LCM message on its own topic; a viewer that
reads too slowly loses messages from its own bounded queue in the server (--backlog), never the
robot's. A message it cannot take (undecodable, another robot's cable count, a pose nothing can be
drawn at) is counted and said, at most every 5 s, and the bridge goes on. Exit status: 0 stopped
(SIGINT, SIGTERM, --duration), 2 bad configuration (the robot file, the types, an option), 3
transient (the port taken, no LCM).
"""
import argparse
import os
import signal
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(TOP, "tools", "lcm"))
sys.path.insert(0, os.path.join(HERE, ".."))

EXIT_CONFIG = 2
EXIT_TRANSIENT = 3


def parse(argv):
    ap = argparse.ArgumentParser(prog="cdpr-foxglove", description=__doc__.splitlines()[0])
    ap.add_argument("--robot", required=True, help="the robot file the program runs")
    ap.add_argument("--prefix", default="CDPR_SIM_", help="channel prefix: CDPR_SIM_ (cdpr-sim), CDPR_ (winch-controller)")
    ap.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0")
    ap.add_argument("--host", default="127.0.0.1", help="address to serve on (127.0.0.1: this machine only)")
    ap.add_argument("--port", type=int, default=8765, help="WebSocket port (0: any free one, printed)")
    ap.add_argument("--rate", type=float, default=30.0, help="scene updates per second (wall clock)")
    ap.add_argument("--backlog", type=int, default=256, help="messages queued per viewer before its oldest are dropped")
    ap.add_argument("--controlled", nargs="+", help="the controlled coordinates, as the program's --controlled")
    ap.add_argument("--tension-scale", type=float, help="N at which a cable's colour tops out (default: the platform's weight)")
    ap.add_argument("--types", help="directory of the generated Python types (package cdpr)")
    ap.add_argument("--cdpr", help="the cdpr CLI that reads the robot file (default: the build's, else on PATH)")
    ap.add_argument("--duration", type=float, default=0.0, help="stop after S seconds (0: run until stopped)")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    if not (0.1 <= a.rate <= 1000.0):
        ap.error("--rate must be within 0.1 .. 1000 Hz")
    if not (0 <= a.port <= 65535):
        ap.error("--port must be within 0 .. 65535")
    if a.backlog < 1 or a.backlog > 100000:
        ap.error("--backlog must be within 1 .. 100000")
    if a.tension_scale is not None and not a.tension_scale > 0:
        ap.error("--tension-scale must be positive")
    if not a.prefix.replace("_", "").isalnum():
        ap.error("--prefix: letters, digits and underscores only (CDPR_SIM_, CDPR_)")
    if a.duration < 0:
        ap.error("--duration must not be negative")
    if a.controlled:
        from cdpr_foxglove.scene import COORDINATES
        bad = [c for c in a.controlled if c not in COORDINATES]
        if bad:
            ap.error(f"--controlled: unknown coordinate {bad[0]} (x y z e1 e2 e3)")
    return a


def cdpr_cli(explicit):
    import shutil
    from cdpr_foxglove.geometry import default_cdpr
    if explicit:
        return explicit
    if os.environ.get("CDPR_CLI") or os.path.exists(default_cdpr(TOP)):
        return default_cdpr(TOP)
    return shutil.which("cdpr") or default_cdpr(TOP)


class Bridge:
    """LCM in, Foxglove out: every message on its topic, the scene at most `rate` per second."""

    def __init__(self, publisher, types, rate):
        self.pub = publisher
        self.types = types
        self.period_ns = int(1e9 / rate)
        self.next_scene = 0
        self.received = 0
        self.unknown = 0
        self.undecodable = 0
        self.scenes = 0
        self.refused = 0  # messages that are not of this robot (another cable count), or undrawable
        self.last_warning = 0.0

    def on_lcm(self, channel, data):
        cls = self.types.get(data[:8])
        if cls is None:
            self.unknown += 1
            return
        now = time.time_ns()
        try:
            msg = cls.decode(data)
        except Exception:  # a truncated or forged datagram with a known fingerprint: not the bridge's end
            self.undecodable += 1
            return
        self.received += 1
        try:
            kind = self.pub.message(channel, msg, now)
        except ValueError as e:  # another robot's (a wrong --robot, or a forged datagram): said, not fatal
            self.refuse(e)
            return
        if self.pub.moves_scene(kind) and now >= self.next_scene:
            # Due times advance by the period, so the rate holds on average over telemetry that
            # does not divide it; late by more than a period (a pause), they restart from now.
            late = now - self.next_scene
            self.next_scene = self.next_scene + self.period_ns if late < self.period_ns else now + self.period_ns
            try:
                if self.pub.scene(now):
                    self.scenes += 1
            except (ValueError, ArithmeticError) as e:  # a pose nothing can be drawn at (NaN, inside a pulley)
                self.refuse(e)

    def refuse(self, e):
        """Counts a message the scene cannot take and says why, at most every 5 s."""
        self.refused += 1
        if time.monotonic() - self.last_warning >= 5.0:
            self.last_warning = time.monotonic()
            print(f"warning: {e} ({self.refused} so far)", file=sys.stderr, flush=True)


def main(argv=None):
    a = parse(sys.argv[1:] if argv is None else argv)
    # SIGINT and SIGTERM are blocked, here before any thread starts (the server's inherit the mask),
    # and polled between LCM's waits: neither interrupts a wait nor lands in another thread.
    signals = {signal.SIGINT, signal.SIGTERM}
    signal.pthread_sigmask(signal.SIG_BLOCK, signals)
    try:
        import foxglove
        import lcm
    except ImportError as e:
        print(f"error: {e}: run through tools/foxglove/cdpr-foxglove (the project's .venv, tools/scripts/setup.sh)",
              file=sys.stderr)
        return EXIT_CONFIG
    import lcm_log
    from cdpr_foxglove.geometry import RobotError, load_robot
    from cdpr_foxglove.publisher import Publisher

    try:
        types = lcm_log.load_types(lcm_log.find_types_dir(a.types))
    except SystemExit as e:
        print(e.code, file=sys.stderr)
        return EXIT_CONFIG
    try:
        robot = load_robot(a.robot, cdpr_cli(a.cdpr))
    except RobotError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_CONFIG
    try:
        lc = lcm.LCM(a.lcm_url)
    except (RuntimeError, OSError) as e:
        print(f"error: no LCM on {a.lcm_url}: {e}", file=sys.stderr)
        return EXIT_TRANSIENT
    context = foxglove.Context()
    pub = Publisher(robot, context, a.controlled, a.tension_scale, prefix=a.prefix)
    bridge = Bridge(pub, types, a.rate)
    try:
        server = foxglove.start_server(name=f"cdpr-foxglove {robot.name}", host=a.host, port=a.port,
                                       context=context, message_backlog_size=a.backlog)
    except RuntimeError as e:
        print(f"error: cannot serve on {a.host}:{a.port}: {e}", file=sys.stderr)
        return EXIT_TRANSIENT
    sub = lc.subscribe(a.prefix + "[A-Z0-9]+", bridge.on_lcm)  # PREFIX + a kind (CDPR_ skips CDPR_SIM_*)
    sub.set_queue_capacity(1000)  # about 2 s of telemetry; beyond, LCM drops (the bridge's, never the robot's)
    print(f"cdpr-foxglove: ws://{a.host}:{server.port} (robot {robot.name}, {robot.n} cables; LCM {a.prefix}* on "
          f"{a.lcm_url}; scene at {a.rate:g} Hz)", flush=True)
    t0 = time.monotonic()
    while signal.sigtimedwait(signals, 0) is None:
        lc.handle_timeout(50)
        if a.duration and time.monotonic() - t0 >= a.duration:
            break
    server.stop()
    lc.unsubscribe(sub)
    elapsed = time.monotonic() - t0
    if not a.quiet:
        print(f"cdpr-foxglove: {bridge.received} LCM messages in {elapsed:.1f} s, {bridge.scenes} scene updates "
              f"({bridge.scenes / elapsed if elapsed > 0 else 0:.1f} Hz), {bridge.unknown} of unknown types, "
              f"{bridge.undecodable} undecodable, {bridge.refused} not drawable; "
              f"CPU {time.process_time():.2f} s",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
