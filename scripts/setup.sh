#!/usr/bin/env bash
# Installs everything defocusmatte needs on Debian 12 (run as root) and builds it
# into ./.venv.  Idempotent: a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES="build-essential cmake ninja-build pkg-config python3-dev python3-venv
  libceres-dev libeigen3-dev libgoogle-glog-dev libgflags-dev libsuitesparse-dev
  libopencv-dev libopencv-contrib-dev libopenimageio-dev openimageio-tools"
missing=""
for p in $DEBIAN_PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup: installing Debian packages:$missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  # shellcheck disable=SC2086
  apt-get install -y -qq --no-install-recommends $missing >/dev/null
fi

PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install -q --upgrade pip
# extras: test (pytest, dask.distributed for the cluster tests), bench (peers, plots)
EXTRAS=${DEFOCUSMATTE_EXTRAS:-test}
echo "setup: building defocusmatte (C++ core, Python package) into .venv"
.venv/bin/python -m pip install -q ".[${EXTRAS}]"
echo "setup: done"
