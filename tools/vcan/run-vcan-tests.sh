#!/usr/bin/env bash
# Runs the CAN test binary against a real kernel vcan0 and checks, from an independent capture by
# can-utils' candump, the CANopen sequence of the bring-up on the wire.
#  - natively where this kernel has SocketCAN (creating vcan0 if needed: root);
#  - otherwise inside a VM: Debian's own kernel under qemu (TCG), an initramfs with busybox, the
#    can, can-raw, can-dev and vcan modules, the (static) test binary and candump.
# With SIM_BINARY and ROBOT_FILE it then runs the host simulation (cdpr-sim: controller, simulated
# drives, plant) over that vcan0: the shaped move of Section VI, checked against the same run on the
# in-process loopback bus (sim-check.py).
# Says which of the two ran. Usage: run-vcan-tests.sh TEST_BINARY [CACHE_DIR [SIM_BINARY ROBOT_FILE]]
set -euo pipefail
bin=$(readlink -f "$1")
cache=$(mkdir -p "${2:-/tmp/cdpr-vcan-vm}" && cd "${2:-/tmp/cdpr-vcan-vm}" && pwd)
sim=${3:+$(readlink -f "$3")}
robot=${4:+$(readlink -f "$4")}
here=$(cd "$(dirname "$0")" && pwd)
bringup_filter='Vcan.DriveMasterBringUpStreamAndShutdown'
# The simulation's move: Section VI's STD_T-IS (the winches at the paper's speed).
sim_args='--from 0.36 -0.82 -0.37 -0.35 0.51 0.12 --to 1.82 0.55 -0.37 0.38 -0.25 0 --max-cable-speed 2 --no-lcm --quiet'
# The same run on the loopback bus, the reference for the run over vcan0.
if [ -n "$sim" ]; then
  "$sim" --robot "$robot" $sim_args --json "$cache/sim-loopback.json" > /dev/null
fi

native_can() {
  python3 - <<'PY' 2>/dev/null
import socket, sys
try:
    socket.socket(socket.PF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
except OSError:
    sys.exit(1)
PY
}

if native_can; then
  echo "vcan runner: this kernel has SocketCAN: running natively"
  if ! ip link show vcan0 >/dev/null 2>&1; then
    modprobe vcan 2>/dev/null || true
    ip link add dev vcan0 type vcan && ip link set up vcan0
  fi
  capture="$cache/capture.log"
  candump -L vcan0 > "$capture" & dump=$!
  # Wait (bounded) until candump's socket is registered on vcan0, so that the capture sees the
  # bring-up's first frame however loaded the machine is (a fixed sleep did not guarantee it).
  for _ in $(seq 200); do
    grep -q '^ *vcan0 ' /proc/net/can/rcvlist_all 2>/dev/null && break
    sleep 0.05
  done
  rc=0
  "$bin" --gtest_filter="$bringup_filter" || rc=$?
  kill "$dump" 2>/dev/null || true
  wait "$dump" 2>/dev/null || true
  "$bin" --gtest_filter="-$bringup_filter:VcanThrottled.*" || rc=$?
  if command -v tc >/dev/null && tc qdisc replace dev vcan0 root tbf rate 200kbit burst 1600 limit 4000 2>/dev/null; then
    CDPR_VCAN_THROTTLED=1 "$bin" --gtest_filter='VcanThrottled.*' || rc=$?
    tc qdisc del dev vcan0 root 2>/dev/null || true
  else
    echo "vcan runner: cannot throttle vcan0 here (tc tbf): the ENOBUFS test did not run"; rc=1
  fi
  "$here/check-capture.sh" "$capture" || rc=$?
  if [ -n "$sim" ]; then
    sim_rc=0
    "$sim" --robot "$robot" $sim_args --can vcan0 --json "$cache/sim-vcan.json" > "$cache/sim-vcan.out" 2>&1 || sim_rc=$?
    cat "$cache/sim-vcan.out"
    python3 "$here/sim-check.py" "$sim_rc" "$cache/sim-vcan.json" "$cache/sim-loopback.json" natively || rc=1
  fi
  exit $rc
fi

echo "vcan runner: no SocketCAN in this kernel: running the tests in a VM with a real vcan0"
for tool in qemu-system-x86_64 cpio candump tc; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool is missing (apt-get install qemu-system-x86 cpio can-utils)"; exit 1; }
done
busybox=/bin/busybox
# The applet list is read whole before grep looks at it: `busybox --list | grep -qx` under pipefail
# failed when grep stopped at the match and busybox died of SIGPIPE writing the next name.
[ -x "$busybox" ] && applets=$("$busybox" --list) && grep -qx insmod <<<"$applets" ||
  { echo "FAIL: busybox-static is missing"; exit 1; }

# Debian's current kernel package, unpacked once into the cache.
# (awk reads all of apt-cache's output: an early `exit` would let apt-cache die of SIGPIPE.)
kernel_package() { apt-cache depends linux-image-amd64 | awk '/Depends: linux-image-[0-9]/ && !p {p = $2} END {print p}'; }
image=$(kernel_package 2>/dev/null || true)
[ -n "$image" ] || { apt-get update -qq; image=$(kernel_package); }
kernel_dir="$cache/$image"
if [ ! -d "$kernel_dir/boot" ]; then
  rm -rf "$kernel_dir" && mkdir -p "$kernel_dir"
  (cd "$cache" && rm -f ./*.deb && apt-get download "$image" >/dev/null && dpkg -x ./"$image"_*.deb "$kernel_dir" && rm -f ./*.deb)
fi
vmlinuz=$(find "$kernel_dir/boot" -name 'vmlinuz-*' -print -quit)
[ -n "$vmlinuz" ] || { echo "FAIL: no kernel image in $image"; exit 1; }

root="$cache/initramfs"
rm -rf "$root" && mkdir -p "$root"/{bin,proc,sys,dev,m,lib/x86_64-linux-gnu,lib64}
cp "$busybox" "$root/bin/busybox"
for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
  src=$(find "$kernel_dir/lib/modules" -path "*/kernel/$m*" -print -quit)
  [ -n "$src" ] || { echo "FAIL: module $m not in $image"; exit 1; }
  case "$src" in
    *.xz) xz -dc "$src" > "$root/m/$(basename "$m")" ;;
    *.zst) zstd -dqc "$src" > "$root/m/$(basename "$m")" ;;
    *) cp "$src" "$root/m/$(basename "$m")" ;;
  esac
done
cp "$bin" "$root/test_vcan"
cp "$(command -v candump)" "$root/candump"
cp "$(command -v tc)" "$root/tc"
dynamic=("$(command -v candump)" "$(command -v tc)")
if [ -n "$sim" ]; then
  cp "$sim" "$root/cdpr-sim"
  cp "$robot" "$root/robot.yaml"
  dynamic+=("$sim")
fi
for lib in $(ldd "${dynamic[@]}" | awk '/=>/ {print $3} /ld-linux/ {print $1}' | sort -u); do
  mkdir -p "$root$(dirname "$lib")" && cp "$lib" "$root$lib"
done
tbf=$(find "$kernel_dir/lib/modules" -path "*/kernel/net/sched/sch_tbf.ko*" -print -quit)
case "$tbf" in
  *.xz) xz -dc "$tbf" > "$root/m/sch_tbf.ko" ;;
  *.zst) zstd -dqc "$tbf" > "$root/m/sch_tbf.ko" ;;
  "") echo "FAIL: sch_tbf not in $image"; exit 1 ;;
  *) cp "$tbf" "$root/m/sch_tbf.ko" ;;
esac
cat > "$root/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev 2>/dev/null
for m in can can-raw can-dev vcan; do insmod /m/\$m.ko || echo "insmod \$m failed"; done
ip link add dev vcan0 type vcan && ip link set up vcan0
export CDPR_IN_VM=1
/candump -L vcan0 > /capture.log &
dump=\$!
# The capture must see the bring-up's first frame: wait (bounded) until candump's socket is
# registered on vcan0 (a row for vcan0 in the kernel's receive lists), not a fixed sleep.
n=0
while [ \$n -lt 200 ] && ! grep -q '^ *vcan0 ' /proc/net/can/rcvlist_all 2>/dev/null; do sleep 0.05; n=\$((n + 1)); done
[ \$n -lt 200 ] || echo "candump is not registered on vcan0 after 10 s (the capture may miss the start)"
rc=0
/test_vcan --gtest_color=no --gtest_filter='$bringup_filter' || rc=\$?
kill \$dump
wait \$dump  # candump has written and closed its capture
/test_vcan --gtest_color=no --gtest_filter='-$bringup_filter:VcanThrottled.*' || rc=\$?
insmod /m/sch_tbf.ko
/tc qdisc replace dev vcan0 root tbf rate 200kbit burst 1600 limit 4000 || echo "tc failed"
CDPR_VCAN_THROTTLED=1 /test_vcan --gtest_color=no --gtest_filter='VcanThrottled.*' || rc=\$?
/tc qdisc del dev vcan0 root 2>/dev/null
if [ -x /cdpr-sim ]; then
  /cdpr-sim --robot /robot.yaml $sim_args --can vcan0 --json /sim.json
  echo "CDPR_SIM_EXIT=\$?"
  echo "=== CDPR SIM BEGIN ==="
  cat /sim.json
  echo "=== CDPR SIM END ==="
fi
echo "=== CDPR CAPTURE BEGIN ==="
cat /capture.log
echo "=== CDPR CAPTURE END ==="
echo "CDPR_VCAN_EXIT=\$rc"
poweroff -f
INIT
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) > "$cache/initrd.gz"

log="$cache/vm.log"
timeout 800 qemu-system-x86_64 -accel tcg -m 512 -nographic -no-reboot -kernel "$vmlinuz" -initrd "$cache/initrd.gz" \
  -append "console=ttyS0 quiet panic=-1" > "$log" 2>&1 || true
tr -d '\r' < "$log" | sed -n '/=== CDPR CAPTURE BEGIN ===/,/=== CDPR CAPTURE END ===/p' | sed '1d;$d' > "$cache/capture.log"
tr -d '\r' < "$log" | sed -n '/=== CDPR SIM BEGIN ===/,/=== CDPR SIM END ===/p' | sed '1d;$d' > "$cache/sim-vcan.json"
tr -d '\r' < "$log" | sed '/=== CDPR CAPTURE BEGIN ===/,/=== CDPR CAPTURE END ===/d;/=== CDPR SIM BEGIN ===/,/=== CDPR SIM END ===/d' | grep -v '^\s*$' || true
rc=$(tr -d '\r' < "$log" | sed -n 's/^CDPR_VCAN_EXIT=\([0-9]*\).*/\1/p' | tail -n 1)
[ -n "$rc" ] || { echo "FAIL: the VM did not report the tests' exit status (see $log)"; exit 1; }
"$here/check-capture.sh" "$cache/capture.log" || rc=1
if [ -n "$sim" ]; then
  sim_rc=$(tr -d '\r' < "$log" | sed -n 's/^CDPR_SIM_EXIT=\([0-9]*\).*/\1/p' | tail -n 1)
  python3 "$here/sim-check.py" "${sim_rc:-none}" "$cache/sim-vcan.json" "$cache/sim-loopback.json" "in the VM" || rc=1
fi
exit "$rc"
