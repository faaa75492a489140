#!/usr/bin/env bash
# The winch-controller service as installed (CTest service_unit, label packaging):
#  1. `systemd-analyze security --offline=true` on the unit as built (the file `cmake --install` and the
#     .deb install verbatim): overall exposure <= 3.0, as the cdpr user, real time left possible
#     (no RestrictRealtime, LimitRTPRIO/LimitMEMLOCK), no capability;
#  2. the package's postinst, in a private mount namespace over a copy of /etc (the machine's own /etc
#     is never touched): the cdpr system user and group, /etc/cdpr 0750 root:cdpr, the key 0640 root:cdpr,
#     a second run changing nothing (the key is kept);
#  3. winch-controller started as that user with no capability at all, only the unit's LimitRTPRIO and
#     LimitMEMLOCK (prlimit, setpriv), in a private network namespace: SCHED_FIFO for the control thread
#     and locked memory are granted, the key is read through the group.
# Usage: service_unit_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd)
unit=$build/packaging/cdpr-winch-controller.service
[ -f "$unit" ] || { echo "FAIL: no $unit (configure the build)"; exit 1; }
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
chmod 755 "$work"

# 1. The exposure score.
if ! command -v systemd-analyze > /dev/null; then
  echo "SKIP: systemd-analyze is missing here (package systemd): the unit's exposure cannot be rated"
  exit 77
fi
systemd-analyze security --offline=true --no-pager "$unit" > "$work/security.txt" 2>&1 || true
score=$(sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\) .*/\1/p' "$work/security.txt")
[ -n "$score" ] || { echo "FAIL: no exposure level in systemd-analyze's output:"; cat "$work/security.txt"; exit 1; }
echo "systemd-analyze security --offline=true: exposure $score ($(sed -n 's/.*Overall exposure level for [^:]*: [0-9.]* //p' "$work/security.txt"))"
awk -v s="$score" 'BEGIN { exit !(s <= 3.0) }' || {
  echo "FAIL: exposure $score > 3.0; what is still open:"; grep "✗" "$work/security.txt"; exit 1; }
grep -q "^User=cdpr$" "$unit" || { echo "FAIL: the unit does not run as the cdpr user"; exit 1; }
grep -q "^CapabilityBoundingSet=$" "$unit" || { echo "FAIL: the unit keeps capabilities"; exit 1; }
if grep -q "^RestrictRealtime=yes" "$unit"; then echo "FAIL: RestrictRealtime=yes forbids SCHED_FIFO"; exit 1; fi
grep -q "^LimitRTPRIO=" "$unit" && grep -q "^LimitMEMLOCK=infinity" "$unit" ||
  { echo "FAIL: no LimitRTPRIO/LimitMEMLOCK: real time would need root"; exit 1; }
grep -q "^RestartPreventExitStatus=2$" "$unit" || { echo "FAIL: a bad configuration (exit 2) would be restarted"; exit 1; }
echo "unit: User=cdpr, no capability, LimitRTPRIO/LimitMEMLOCK, RestartPreventExitStatus=2"

# 2. and 3. need a private mount namespace (the copy of /etc) and root.
if [ "$(id -u)" != 0 ] || ! unshare -m -n true 2> /dev/null; then
  echo "SKIP (postinst, run as cdpr): needs root and private mount/network namespaces"; exit 77
fi
cp -a /etc "$work/etc"
mkdir -p "$work/etc/cdpr"
install -m 0644 "$src/targets/robots/unibo-4cable.yaml" "$work/etc/cdpr/robot.yaml"
install -m 0644 "$src/packaging/winch-controller.conf" "$work/etc/cdpr/winch-controller.conf"
# The cdpr user runs what the package installs, from where it installs it: the program is copied out
# of the build tree and the robot is read from /etc/cdpr, so the test passes wherever the checkout
# lives (under root's 0700 home directory the cdpr user can enter neither the source nor the build).
install -d -m 0755 "$work/bin"
install -m 0755 "$build/targets/winch-controller/winch-controller" "$work/bin/winch-controller"
robot=/etc/cdpr/robot.yaml
cat > "$work/inside.sh" <<INSIDE
set -euo pipefail
mount --make-rprivate /
mount --bind "$work/etc" /etc
export PATH="$build/tools:\$PATH"
sh "$src/packaging/postinst" configure
ls -ld /etc/cdpr; ls -l /etc/cdpr
getent passwd cdpr
key1=\$(sha256sum /etc/cdpr/command.key)
sh "$src/packaging/postinst" configure
[ "\$key1" = "\$(sha256sum /etc/cdpr/command.key)" ] || { echo "FAIL: a second postinst replaced the key"; exit 1; }
echo "postinst twice: the key kept"
ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
# The unit's limits, when this machine lets root raise them (CAP_SYS_RESOURCE); else the current ones.
limits=(prlimit --rtprio=95:95 --memlock=unlimited:unlimited --)
if ! prlimit --rtprio=95:95 -- true 2> /dev/null; then limits=(); echo "no CAP_SYS_RESOURCE here"; fi
"\${limits[@]}" setpriv --reuid=cdpr --regid=cdpr --clear-groups --inh-caps=-all --bounding-set=-all --no-new-privs -- \
  "$work/bin/winch-controller" --robot "$robot" --command-key /etc/cdpr/command.key \
  --duration 0.5 --quiet > "$work/run.out" 2>&1 || { echo "FAIL: winch-controller as cdpr:"; cat "$work/run.out"; exit 1; }
INSIDE
unshare -m -n bash "$work/inside.sh" > "$work/inside.out" 2>&1 || { cat "$work/inside.out"; exit 1; }
cat "$work/inside.out"
line() { grep -E "$1" "$2" > /dev/null; }
line '^drwxr-x--- [0-9]+ root cdpr .* /etc/cdpr$' "$work/inside.out" || { echo "FAIL: /etc/cdpr is not 0750 root:cdpr"; exit 1; }
line '^-rw-r----- 1 root cdpr .* command.key$' "$work/inside.out" || { echo "FAIL: the key is not 0640 root:cdpr"; exit 1; }
line '^-rw-r----- 1 root cdpr .* robot.yaml$' "$work/inside.out" || { echo "FAIL: robot.yaml is not 0640 root:cdpr"; exit 1; }
line '^cdpr:x:[0-9]+:[0-9]+:.*:/var/lib/cdpr:/usr/sbin/nologin$' "$work/inside.out" || { echo "FAIL: no cdpr system user"; exit 1; }
if line '^no CAP_SYS_RESOURCE here' "$work/inside.out"; then
  # Here the hard RLIMIT_RTPRIO is 0 and root cannot raise it: the unit's LimitRTPRIO cannot be
  # reproduced. What is checked: it runs as cdpr without capabilities and says it has no SCHED_FIFO.
  line 'SCHED_FIFO not permitted' "$work/run.out" ||
    { echo "FAIL: SCHED_FIFO granted with a hard RLIMIT_RTPRIO of 0 and no capability?"; cat "$work/run.out"; exit 1; }
  echo "NOT CHECKED on this machine (no CAP_SYS_RESOURCE, hard RLIMIT_RTPRIO $(ulimit -Hr)): SCHED_FIFO under the unit's LimitRTPRIO (ctest realtime_limits checks it in a VM)"
else
  line 'SCHED_FIFO priority' "$work/run.out" && ! line 'SCHED_FIFO not permitted' "$work/run.out" ||
    { echo "FAIL: SCHED_FIFO not granted to the cdpr user under LimitRTPRIO:"; cat "$work/run.out"; exit 1; }
  line 'memory locked' "$work/run.out" || { echo "FAIL: mlockall not granted under LimitMEMLOCK:"; cat "$work/run.out"; exit 1; }
fi
line 'summary|stopped cleanly' "$work/run.out" || { echo "FAIL: winch-controller as cdpr did not finish cleanly:"; cat "$work/run.out"; exit 1; }
echo "winch-controller as cdpr, no capability: $(grep -E 'SCHED_FIFO|memory locked' "$work/run.out" | sed 's/^\[[^]]*\] //' | paste -sd ';' -)"
echo "service_unit: PASS"
