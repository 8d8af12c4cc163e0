#!/usr/bin/env bash
# LCM's spy on shoal's bus, decoding every shoal channel: `make spy` (or scripts/lcm-spy.sh
# [BUILD] [lcm-spy options]). Debian's lcm-spy wrapper passes -Xincgc, which Java 17 refuses;
# this runs the same class, lcm.spy.Spy, with Debian's lcm.jar and shoal's types jar. Installs
# liblcm-java and a headless JDK (for the types jar) the first time it is used.
#   scripts/lcm-spy.sh build --lcm-url 'udpm://239.255.76.67:7668?ttl=0'        the main bus
#   scripts/lcm-spy.sh build --lcm-url 'udpm://239.255.76.67:7869?ttl=0'        robot 1's cameras
# (a robot's camera bus is the main bus's port + 200 + id, its robot bus port + 100 + id).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=build
if [[ $# -gt 0 && $1 != -* ]]; then build=$1; shift; fi
[[ $build = /* ]] || build=$root/$build

need=()
for p in liblcm-java libjchart2d-java; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
command -v javac > /dev/null || need+=(default-jdk-headless)
if [[ ${#need[@]} -gt 0 ]]; then
  echo "lcm-spy: installing ${need[*]}"
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
jar=$build/share/java/shoal-lcmtypes.jar
if [[ ! -f $jar ]]; then
  # Configured before a JDK was there: configure again, so that the jar's target exists.
  cmake "$build" > /dev/null
  cmake --build "$build" --target shoal_lcmtypes_jar
fi
url_given=0
for a in "$@"; do [[ $a == --lcm-url* || $a == -l ]] && url_given=1; done
args=("$@")
[[ $url_given == 1 ]] || args+=(--lcm-url "${LCM_DEFAULT_URL:-udpm://239.255.76.67:7668?ttl=0}")
exec java -Djava.net.preferIPv4Stack=true -Xmx256m -ea \
  -cp "/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$jar" lcm.spy.Spy "${args[@]}"
