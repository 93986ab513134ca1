#!/usr/bin/env bash
# Installs everything defocusmatte needs on Debian 12 (run as root) and builds it
# into ./.venv.  Idempotent: a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES="build-essential cmake ninja-build pkg-config python3-dev python3-venv
  libceres-dev libeigen3-dev libgoogle-glog-dev libgflags-dev libsuitesparse-dev
  libopencv-dev libopencv-contrib-dev libopenimageio-dev openimageio-tools libcli11-dev"
missing=""
for p in $DEBIAN_PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup: installing Debian packages:$missing"
  export DEBIAN_FRONTEND=noninteractive
  # wait (up to 10 minutes) for another apt/dpkg process to let go of the lock
  apt-get -o DPkg::Lock::Timeout=600 update -qq
  # shellcheck disable=SC2086
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends $missing >/dev/null
fi

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
# extras: test (pytest, hypothesis, dask.distributed for the cluster tests), bench (peers, plots)
EXTRAS=${DEFOCUSMATTE_EXTRAS:-test}
# Rebuild only when a source, the build files or the extras changed since the last build.
stamp=.venv/.defocusmatte-build
sources=$( { echo "extras=${EXTRAS}"; find cpp python CMakeLists.txt pyproject.toml -type f \
             -not -path '*/__pycache__/*' -print0 | sort -z | xargs -0 sha256sum; } | sha256sum | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$sources" ] && .venv/bin/python -c "import defocusmatte._core" 2>/dev/null \
   && [ -x .venv/bin/defocusmatte-cli ]; then
  echo "setup: defocusmatte is up to date in .venv"
  exit 0
fi
.venv/bin/python -m pip install -q --upgrade pip
echo "setup: building defocusmatte (C++ core, Python package) into .venv"
.venv/bin/python -m pip install -q ".[${EXTRAS}]"
echo "$sources" > "$stamp"
echo "setup: done"
