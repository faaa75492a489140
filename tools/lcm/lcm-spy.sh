#!/usr/bin/env bash
# lcm-spy with the cdpr types, on Java 17 (Debian's lcm-spy script passes -Xincgc, which Java 17
# refuses). Usage: tools/lcm/lcm-spy.sh [--lcm-url URL] [--controller FILE.pub|ed25519:HEX] [TYPES_JAR]
#   default URL: udpm://239.255.76.67:7667?ttl=0; default jar: the build's (or $CDPR_LCM_JAR).
#   --controller: the identity the "Check signatures" view of NONCE, EVENTS and PLAN checks against.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
url='udpm://239.255.76.67:7667?ttl=0'
# Installed (bin/cdpr-lcm-spy): the jar beside it in share/cdpr; in the source tree: the build's.
if [ -n "${CDPR_LCM_JAR:-}" ]; then jar=$CDPR_LCM_JAR
elif [ -f "$here/../share/cdpr/cdpr-lcm-types.jar" ]; then jar=$here/../share/cdpr/cdpr-lcm-types.jar
else jar=$here/../../build/host/lcm/cdpr-lcm-types.jar; fi
while [ $# -gt 0 ]; do
  case "$1" in
    --lcm-url) url=$2; shift 2 ;;
    --lcm-url=*) url=${1#--lcm-url=}; shift ;;
    --controller) export CDPR_CONTROLLER=$2; shift 2 ;;
    *) jar=$1; shift ;;
  esac
done
[ -f "$jar" ] || { echo "error: no types jar at $jar (build first, or give its path)" >&2; exit 2; }
for j in /usr/share/java/lcm.jar /usr/share/java/jchart2d.jar; do
  [ -f "$j" ] || { echo "error: $j is missing (apt-get install liblcm-java libjchart2d-java)" >&2; exit 2; }
done
# Spy finds message types on CLASSPATH as well as -cp: set both.
export CLASSPATH="/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$jar"
export LCM_DEFAULT_URL="$url"  # (the signature view's own subscription)
exec java -Djava.net.preferIPv4Stack=true -cp "$CLASSPATH" lcm.spy.Spy --lcm-url="$url"
