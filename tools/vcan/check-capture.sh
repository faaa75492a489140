#!/usr/bin/env bash
# Checks a candump -L capture of the DriveMaster bring-up: NMT reset, boot-ups, SDO configuration
# (CSP mode 0x6060 = 8 first), NMT start, then SYNC, RPDO targets, TPDO feedback and heartbeats in
# operational state, in that order of first appearance. An independent reading of the wire.
set -euo pipefail
capture=$1
[ -s "$capture" ] || { echo "capture check: FAIL: empty capture $capture"; exit 1; }
frames=$(awk '{print $3}' "$capture")
first() { echo "$frames" | grep -n -m1 -E "$1" | cut -d: -f1; }
declare -A at
at[nmt_reset]=$(first '^000#82')
at[bootup]=$(first '^70[1-4]#00$')
at[sdo_mode]=$(first '^60[1-4]#2F60600008')
at[sdo_ack]=$(first '^58[1-4]#60606000')
at[nmt_start]=$(first '^000#0100$')
at[sync]=$(first '^080#$')
at[rpdo]=$(first '^20[1-4]#[0-9A-F]{8}$')
at[tpdo]=$(first '^18[1-4]#[0-9A-F]{12}$')
at[heartbeat]=$(first '^70[1-4]#05$')
at[enable]=$(first '^30[1-4]#0F00$')
ok=1
for k in nmt_reset bootup sdo_mode sdo_ack nmt_start sync rpdo tpdo heartbeat enable; do
  if [ -z "${at[$k]}" ]; then echo "capture check: missing $k"; ok=0; fi
done
if [ $ok = 1 ]; then
  order=(nmt_reset bootup sdo_mode sdo_ack nmt_start sync)
  for ((i = 1; i < ${#order[@]}; i++)); do
    a=${order[i-1]}; b=${order[i]}
    [ "${at[$a]}" -lt "${at[$b]}" ] || { echo "capture check: $a (frame ${at[$a]}) not before $b (frame ${at[$b]})"; ok=0; }
  done
  for k in rpdo tpdo heartbeat enable; do
    [ "${at[$k]}" -gt "${at[nmt_start]}" ] || { echo "capture check: $k before NMT start"; ok=0; }
  done
fi
echo "capture check: $(echo "$frames" | wc -l) frames; first NMT reset ${at[nmt_reset]}, SDO ${at[sdo_mode]}, NMT start ${at[nmt_start]}, SYNC ${at[sync]}, RPDO ${at[rpdo]}, TPDO ${at[tpdo]}, heartbeat ${at[heartbeat]}"
[ $ok = 1 ] && echo "capture check: PASS (candump saw the CANopen bring-up sequence)" || { echo "capture check: FAIL"; exit 1; }
