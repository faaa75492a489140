#!/usr/bin/env bash
# Runs one command against a real kernel vcan0 with the host's own userland (python, venvs, the
# build tree's dynamically linked programs), and says where it ran:
#  - natively where this kernel has SocketCAN (vcan0 created if missing: root);
#  - otherwise in a VM: Debian's own kernel under qemu (TCG), a small initramfs (busybox, the CAN
#    and 9p modules) that mounts the host's root file system read-only over virtio-9p, mounts
#    proc, sys, dev and a tmpfs /run inside it, mounts WORK_DIR read-write at the same path (TMPDIR
#    and HOME are WORK_DIR/tmp), and runs the command chrooted there. The command sees the same paths as on the host; only
#    WORK_DIR is writable (its results come back through it).
# Why 9p rather than python packed into the initramfs: python, the project-local venv and the
# programs' shared libraries are used as installed, nothing is copied or linked statically, and
# the initramfs stays a few MB (about 0.5 s to build).
# Usage: run-in-vm.sh WORK_DIR COMMAND [ARGS...]   (exit status: the command's)
# The command gets CDPR_INTEROP_WHERE=natively|"in the VM" in its environment.
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: run-in-vm.sh WORK_DIR COMMAND [ARGS...]"; exit 2; }
work=$(mkdir -p "$1" && cd "$1" && pwd)
shift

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
  echo "vm runner: this kernel has SocketCAN: running natively"
  if ! ip link show vcan0 >/dev/null 2>&1; then
    modprobe vcan 2>/dev/null || true
    ip link add dev vcan0 type vcan && ip link set up vcan0
  fi
  CDPR_INTEROP_WHERE=natively "$@"
  exit $?
fi

echo "vm runner: no SocketCAN in this kernel: running in a VM with a real vcan0 (host root over 9p, read-only)"
for tool in qemu-system-x86_64 cpio; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool is missing (apt-get install qemu-system-x86 cpio)"; exit 1; }
done
busybox=/bin/busybox
[ -x "$busybox" ] || { echo "FAIL: busybox-static is missing"; exit 1; }
grep -qx insmod <<<"$("$busybox" --list)" || { echo "FAIL: $busybox has no insmod (busybox-static)"; exit 1; }

# Debian's current kernel package, unpacked once into the work directory (or into
# CDPR_VM_KERNEL_CACHE, which the CTest runs share: they run one at a time).
cache="$work/vm"
mkdir -p "$cache"
kernels=${CDPR_VM_KERNEL_CACHE:-$cache}
mkdir -p "$kernels"
kernel_image() { awk '/Depends: linux-image-[0-9]/ {print $2; exit}' <<<"$(apt-cache depends linux-image-amd64 2>/dev/null)"; }
image=$(kernel_image)
[ -n "$image" ] || { apt-get update -qq; image=$(kernel_image); }
kernel_dir="$kernels/$image"
if [ ! -d "$kernel_dir/boot" ]; then
  rm -rf "$kernel_dir" && mkdir -p "$kernel_dir"
  (cd "$kernels" && rm -f ./*.deb && apt-get download "$image" >/dev/null && dpkg -x ./"$image"_*.deb "$kernel_dir" && rm -f ./*.deb)
fi
vmlinuz=$(ls "$kernel_dir"/boot/vmlinuz-*)

root="$cache/initramfs"
rm -rf "$root" && mkdir -p "$root"/{bin,proc,sys,dev,host,m}
cp "$busybox" "$root/bin/busybox"
# In dependency order (each module's depends= line): CAN (can-bcm: python-can's periodic sends), then
# virtio-pci and 9p.
modules=(net/can/can net/can/can-raw net/can/can-bcm drivers/net/can/dev/can-dev drivers/net/can/vcan
         drivers/virtio/virtio_ring drivers/virtio/virtio drivers/virtio/virtio_pci_modern_dev
         drivers/virtio/virtio_pci_legacy_dev drivers/virtio/virtio_pci net/9p/9pnet net/9p/9pnet_virtio
         fs/netfs/netfs fs/fscache/fscache fs/9p/9p)
names=()
for m in "${modules[@]}"; do
  src=$(find "$kernel_dir/lib/modules" -path "*/kernel/$m.ko*" -print -quit)
  [ -n "$src" ] || { echo "FAIL: module $m not in $image"; exit 1; }
  name=$(basename "$m")
  case "$src" in
    *.xz) xz -dc "$src" > "$root/m/$name.ko" ;;
    *.zst) zstd -dqc "$src" > "$root/m/$name.ko" ;;
    *) cp "$src" "$root/m/$name.ko" ;;
  esac
  names+=("$name")
done
# The command and its directory, quoted for bash in the VM (read from files: no second quoting).
printf '%q ' "$@" > "$root/command"
printf '%q' "$PWD" > "$root/cwd"
cat > "$root/init" <<INIT
#!/bin/busybox sh
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in ${names[*]}; do insmod /m/\$m.ko || echo "vm runner: insmod \$m failed"; done
ip link set up lo
ip link add dev vcan0 type vcan && ip link set up vcan0
mount -t 9p -o trans=virtio,version=9p2000.L,ro,msize=262144,cache=loose hostroot /host || echo "vm runner: no host root"
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
mount -t tmpfs run /host/run
mount -t 9p -o trans=virtio,version=9p2000.L,msize=262144 work /host$work || echo "vm runner: no work directory"
mkdir -p /host$work/tmp
cd /host
chroot /host /usr/bin/env -i PATH=/usr/local/bin:/usr/bin:/bin:/usr/sbin:/sbin HOME=$work/tmp TMPDIR=$work/tmp \
  LANG=C.UTF-8 PYTHONDONTWRITEBYTECODE=1 CDPR_IN_VM=1 CDPR_INTEROP_WHERE="in the VM" \
  /bin/bash -c "cd \$(cat /cwd) && exec \$(cat /command)"
echo "CDPR_VM_EXIT=\$?"
sync
umount /host$work
poweroff -f
INIT
chmod +x "$root/init"
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) > "$cache/initrd.gz"

log="$cache/vm.log"
rc=0
timeout "${CDPR_VM_TIMEOUT:-600}" qemu-system-x86_64 -accel tcg -smp 2 -m 1024 -nographic -no-reboot -kernel "$vmlinuz" \
  -initrd "$cache/initrd.gz" -append "console=ttyS0 quiet panic=-1" \
  -virtfs local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap \
  -virtfs local,path="$work",mount_tag=work,security_model=none,multidevs=remap > "$log" 2>&1 || rc=$?
tr -d '\r' < "$log" | grep -v '^CDPR_VM_EXIT=' || true
[ "$rc" = 0 ] || echo "vm runner: qemu exited with $rc (timeout 124)"
status=$(tr -d '\r' < "$log" | sed -n 's/^CDPR_VM_EXIT=\([0-9]*\).*/\1/p' | tail -n 1)
[ -n "$status" ] || { echo "FAIL: the VM did not report the command's exit status (see $log)"; exit 1; }
exit "$status"
