#!/usr/bin/env bash
# Checks a candump -L capture of the DriveMaster bring-up: NMT reset, boot-ups, SDO configuration
# (CSP mode 0x6060 = 8 first; the master's heartbeat as each drive's consumer, 0x1016, with a fault
# on its loss, 0x6007; the drive's own reactions: the quick-stop ramp 0x6085, the quick stop option
# 0x605A = 6 and the fault reaction 0x605E = 2, the robot files' defaults), NMT start, then SYNC, RPDO targets, TPDO feedback, the drives' and the
# master's heartbeats in operational state, in that order of first appearance. An independent
# reading of the wire.
#
# Deterministic with no terminal and no standard input: the capture is read by awk from the file
# (no `echo | grep -m1` pipe, whose writer dies of SIGPIPE under pipefail when grep stops early),
# and every way out says why.
set -euo pipefail
trap 'echo "capture check: FAIL: the script itself failed at line $LINENO (exit $?)"' ERR
capture=${1:-}
[ -n "$capture" ] || { echo "capture check: FAIL: usage: check-capture.sh CANDUMP_LOG"; exit 1; }
[ -s "$capture" ] || { echo "capture check: FAIL: empty or missing capture $capture"; exit 1; }
master=${CDPR_MASTER_NODE_HEX:-7F}  # the master's node id (MasterConfig::master_node_id)

# Line number of the first frame (third field of candump -L: ID#DATA) matching an extended regex,
# or nothing. (Debian's awk is mawk: no {n} intervals, so hex digits are spelled out.)
x='[0-9A-F]'
x4="$x$x$x$x"
first() { awk -v re="$1" '$3 ~ re { print NR; found = 1; exit } END { if (!found) print "" }' "$capture"; }
frames=$(awk 'END { print NR }' "$capture")

declare -A at
at[nmt_reset]=$(first '^000#82')
at[bootup]=$(first '^70[1-4]#00$')
at[sdo_mode]=$(first '^60[1-4]#2F60600008')
at[sdo_ack]=$(first '^58[1-4]#60606000')
at[sdo_consumer]=$(first "^60[1-4]#23161001${x4}${master}00$")
at[sdo_abort_option]=$(first '^60[1-4]#2B0760000100')
at[sdo_quick_stop_ramp]=$(first "^60[1-4]#23856000${x4}${x4}$")
at[sdo_quick_stop_option]=$(first '^60[1-4]#2B5A600006000000$')
at[sdo_fault_reaction]=$(first '^60[1-4]#2B5E600002000000$')
at[nmt_start]=$(first '^000#0100$')
at[sync]=$(first '^080#$')
at[rpdo]=$(first "^20[1-4]#${x4}${x4}$")
at[tpdo]=$(first "^18[1-4]#${x4}${x4}${x4}$")
at[heartbeat]=$(first '^70[1-4]#05$')
at[master_heartbeat]=$(first "^7${master}#05$")
at[enable]=$(first '^30[1-4]#0F00$')
ok=1
for k in nmt_reset bootup sdo_mode sdo_ack sdo_consumer sdo_abort_option sdo_quick_stop_ramp sdo_quick_stop_option \
         sdo_fault_reaction nmt_start sync rpdo tpdo heartbeat master_heartbeat enable; do
  if [ -z "${at[$k]}" ]; then echo "capture check: missing $k in $frames frames"; ok=0; fi
done
if [ $ok = 1 ]; then
  order=(nmt_reset bootup sdo_mode sdo_ack nmt_start sync)
  for ((i = 1; i < ${#order[@]}; i++)); do
    a=${order[i-1]}; b=${order[i]}
    if [ "${at[$a]}" -ge "${at[$b]}" ]; then
      echo "capture check: $a (frame ${at[$a]}) not before $b (frame ${at[$b]})"; ok=0
    fi
  done
  for k in sdo_consumer sdo_abort_option sdo_quick_stop_ramp sdo_quick_stop_option sdo_fault_reaction; do
    if [ "${at[$k]}" -ge "${at[nmt_start]}" ]; then echo "capture check: $k (frame ${at[$k]}) not before NMT start"; ok=0; fi
  done
  for k in rpdo tpdo heartbeat master_heartbeat enable; do
    if [ "${at[$k]}" -le "${at[nmt_start]}" ]; then echo "capture check: $k (frame ${at[$k]}) before NMT start"; ok=0; fi
  done
fi
echo "capture check: $frames frames; first NMT reset ${at[nmt_reset]}, SDO ${at[sdo_mode]}, consumer 0x1016 ${at[sdo_consumer]}," \
     "reactions 0x6085/0x605A/0x605E ${at[sdo_quick_stop_ramp]}/${at[sdo_quick_stop_option]}/${at[sdo_fault_reaction]}," \
     "NMT start ${at[nmt_start]}, SYNC ${at[sync]}, RPDO ${at[rpdo]}, TPDO ${at[tpdo]}, heartbeat ${at[heartbeat]}," \
     "master heartbeat ${at[master_heartbeat]}"
if [ $ok = 1 ]; then
  echo "capture check: PASS (candump saw the CANopen bring-up sequence)"
else
  echo "capture check: FAIL (see the lines above)"
  exit 1
fi
