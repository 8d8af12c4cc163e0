#!/usr/bin/env bash
# Makes the project's Python environment BUILD/venv from scripts/venv-requirements.txt (pinned):
# Debian's python3 with its system site packages, plus what Debian does not package. A no-op
# when it is up to date.
# Usage: scripts/install-venv.sh [BUILD]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
venv=$build/venv
req=$here/venv-requirements.txt
stamp=$venv/.requirements
if [[ -x $venv/bin/python3 && -f $stamp ]] && cmp -s "$req" "$stamp"; then exit 0; fi
echo "install-venv: making $venv ($(grep -v '^#' "$req" | tr '\n' ' '))"
mkdir -p "$build"
/usr/bin/python3 -m venv --system-site-packages --clear "$venv"
"$venv/bin/python3" -m pip install --quiet --disable-pip-version-check --no-input -r "$req"

# The package shoal of this build tree (message types, shoal.node) on the venv's path.
site=$("$venv/bin/python3" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
echo "$(cd "$build" && pwd)/python" > "$site/shoal-build.pth"
# Rerun's analytics off, in a configuration of the venv's own (shoal-view points Rerun there).
venv_abs=$(cd "$venv" && pwd)
XDG_CONFIG_HOME=$venv_abs/rerun-config XDG_DATA_HOME=$venv_abs/rerun-data \
  "$venv/bin/rerun" analytics disable > /dev/null 2>&1
cp "$req" "$stamp"
