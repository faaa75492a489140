#!/usr/bin/env bash
# The package as people install it (CTest label "packaging", run alone):
#  1. `cmake --install` of the build into a scratch root (DESTDIR): the install tree is listed;
#  2. examples/ configured against that root (find_package(cdpr), not the build tree), built and run;
#  3. the Debian package (cpack -G DEB), unpacked into another scratch root: its control data, the
#     systemd unit and /etc files, and example 02 built against the unpacked files;
#  4. the option combinations: the core alone (-DCDPR_BUILD_HOST=OFF), core + host without tests, and the two
#     programs without Ceres and without a JDK (estimation, identification and the jar off).
# Usage: package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd)
work=$build/packaging-test
rm -rf "$work"; mkdir -p "$work"
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build/CMakeCache.txt")
gen=(-G Ninja -DCMAKE_BUILD_TYPE=Release)

# 1. Install.
DESTDIR="$work/stage" cmake --install "$build" > "$work/install.log"
root="$work/stage$prefix"
config=$(find "$root" -path '*/cmake/cdpr/cdprConfig.cmake' -print -quit)
[ -n "$config" ] || { echo "FAIL: no cmake/cdpr/cdprConfig.cmake under $root"; exit 1; }
echo "find_package(cdpr) config: ${config#$work/stage}"
(cd "$work/stage" && find . -type f -o -type l | sort) > "$work/install-tree.txt"
echo "install tree ($(wc -l < "$work/install-tree.txt") files), by directory:"
sed 's|/[^/]*$||' "$work/install-tree.txt" | sort | uniq -c | sed 's/^/  /'

# 2. The examples against the installed package only.
cmake -S "$src/examples" -B "$work/examples" "${gen[@]}" -DCMAKE_PREFIX_PATH="$root" \
  -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON > "$work/examples-configure.log"
found=$(sed -n 's/^cdpr_DIR:PATH=//p' "$work/examples/CMakeCache.txt")
case "$found" in "$root"/*) ;; *) echo "FAIL: the examples found cdpr at $found, not in the installed tree"; exit 1 ;; esac
cmake --build "$work/examples" > "$work/examples-build.log"
for e in 01_inverse_kinematics 02_natural_frequencies 03_shaped_move 04_drive_master; do
  "$work/examples/example_$e" > "$work/$e.out" || { echo "FAIL: example $e"; cat "$work/$e.out"; exit 1; }
  echo "example $e: $(head -n 1 "$work/$e.out")"
done
# 05 subscribes to LCM: inside a private network namespace, with cdpr-sim (installed) publishing.
if unshare -n true 2>/dev/null; then
  unshare -n bash -c "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo && \
    { '$root/bin/cdpr-sim' --robot '$root/share/cdpr/robots/unibo-4cable.yaml' --from 0.36 -0.82 -0.37 0 0 0.12 \
        --to 1.82 0.55 -0.37 0 0 0 --realtime --quiet > /dev/null 2>&1 & sim=\$!; \
      '$work/examples/example_05_lcm_telemetry' 3 CDPR_SIM_; rc=\$?; kill \$sim 2> /dev/null; wait \$sim 2> /dev/null; exit \$rc; }" \
    > "$work/05.out"
  grep -qE "^[1-9][0-9]* setpoint messages" "$work/05.out" || { echo "FAIL: example 05 heard nothing"; cat "$work/05.out"; exit 1; }
  echo "example 05_lcm_telemetry: $(tail -n 1 "$work/05.out")"
else
  echo "example 05_lcm_telemetry: built (no network namespace here to run it in)"
fi

# 3. The Debian package.
(cd "$build" && cpack -G DEB -B "$work/deb" > "$work/cpack.log")
deb=$(ls "$work"/deb/*.deb)
dpkg-deb -x "$deb" "$work/debroot"
dpkg-deb -e "$deb" "$work/debroot/DEBIAN"
for f in usr/bin/winch-controller usr/bin/cdpr usr/bin/cdpr-sim usr/bin/cdpr-lcm-spy usr/share/cdpr/cdpr-lcm-types.jar \
         usr/share/cdpr/robots/unibo-4cable.yaml usr/include/cdpr/host/sim/plant.hpp usr/include/cdpr/setpoint_t.hpp \
         lib/systemd/system/cdpr-winch-controller.service etc/cdpr/robot.yaml etc/cdpr/winch-controller.conf; do
  [ -e "$work/debroot/$f" ] || { echo "FAIL: the .deb has no /$f"; exit 1; }
done
[ -n "$(find "$work/debroot/usr" -path '*/cmake/cdpr/cdprConfig.cmake')" ] || { echo "FAIL: the .deb has no cdprConfig.cmake"; exit 1; }
grep -q "^/etc/cdpr/robot.yaml" "$work/debroot/DEBIAN/conffiles" || { echo "FAIL: /etc files are not conffiles"; exit 1; }
# The unit the .deb installs is the one service_unit rates (exposure <= 3.0); its postinst makes the user.
cmp "$work/debroot/lib/systemd/system/cdpr-winch-controller.service" "$build/packaging/cdpr-winch-controller.service" ||
  { echo "FAIL: the .deb's unit is not the one built (and rated by service_unit)"; exit 1; }
grep -q "^User=cdpr" "$work/debroot/lib/systemd/system/cdpr-winch-controller.service"
grep -q "adduser --system" "$work/debroot/DEBIAN/postinst" || { echo "FAIL: the .deb's postinst makes no cdpr user"; exit 1; }
grep -q "^Depends:.*adduser" "$work/debroot/DEBIAN/control" || { echo "FAIL: the .deb does not depend on adduser"; exit 1; }
echo "deb: $(basename "$deb"), $(du -k "$deb" | cut -f1) KB; Depends: $(sed -n 's/^Depends: //p' "$work/debroot/DEBIAN/control" | cut -c1-120)..."
# The unit refuses an invalid robot file: its ExecStartPre exits 2 with the reason.
printf 'name: broken\ncables: []\n' > "$work/bad-robot.yaml"
if "$root/bin/cdpr" check --robot "$work/bad-robot.yaml" 2> "$work/check.err"; then echo "FAIL: cdpr check accepted a bad file"; exit 1; fi
echo "service pre-check on a bad robot file: $(head -n 1 "$work/check.err")"
cmake -S "$src/examples" -B "$work/examples-deb" "${gen[@]}" -DCMAKE_PREFIX_PATH="$work/debroot/usr" > "$work/examples-deb.log"
cmake --build "$work/examples-deb" --target example_02_natural_frequencies > /dev/null
"$work/examples-deb/example_02_natural_frequencies" > /dev/null
echo "example 02 against the unpacked .deb: built and ran"

# 4. Option combinations.
cmake -S "$src" -B "$work/core-only" "${gen[@]}" -DCDPR_BUILD_HOST=OFF > "$work/core-only.log"
cmake --build "$work/core-only" > /dev/null
echo "options: core alone (CDPR_BUILD_HOST=OFF): configured and built"
cmake -S "$src" -B "$work/no-tests" "${gen[@]}" -DCDPR_BUILD_TESTS=OFF -DCDPR_BUILD_EXAMPLES=ON > "$work/no-tests.log"
cmake --build "$work/no-tests" -j"$(nproc)" > /dev/null
echo "options: core + host + tools + examples, no tests: configured and built"
# The programs alone: neither Ceres nor a JDK (CMake is not even allowed to look for them).
cmake -S "$src" -B "$work/programs-only" "${gen[@]}" -DCDPR_BUILD_ESTIMATION=OFF -DCDPR_BUILD_IDENTIFICATION=OFF \
  -DCDPR_BUILD_JAVA=OFF -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DCMAKE_DISABLE_FIND_PACKAGE_Java=ON > "$work/programs-only.log"
cmake --build "$work/programs-only" -j"$(nproc)" --target winch-controller cdpr-sim > /dev/null
if grep -q "^Ceres_DIR" "$work/programs-only/CMakeCache.txt"; then echo "FAIL: the programs-only build looked for Ceres"; exit 1; fi
echo "options: winch-controller and cdpr-sim without Ceres and without a JDK: configured and built"
echo "packaging: PASS"
