#!/usr/bin/env bash
# Installs every Debian 12 package that coplan's build, tests and benchmarks use. Idempotent:
# does nothing when all are present. Run as root (or with sudo available).
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git python3
  libeigen3-dev                 # linear algebra
  libxsimd-dev                  # SIMD batches and sin/cos for Newton-Euler over several states (rneaBatch)
  libyaml-cpp-dev               # robot and scene files
  libompl-dev                   # planners
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libode-dev  # OMPL's CMake config needs these
  libfcl-dev libccd-dev         # collision checking
  libassimp-dev                 # mesh loading
  liburdfdom-dev liburdfdom-headers-dev libconsole-bridge-dev libtinyxml-dev libtinyxml2-dev  # URDF import (urdfdom), SRDF (tinyxml2)
  libcli11-dev nlohmann-json3-dev  # command line and JSON output
  libgtest-dev libgmock-dev     # tests
  libbenchmark-dev              # microbenchmarks
  liborocos-kdl-dev             # independent dynamics answers in tests and benchmarks
  gnuplot-nox                   # plan-and-verify --plot figures
  ompl-demos                    # ompl_benchmark_statistics: benchmark logs -> SQLite (benchmarks/)
  nodejs chromium               # --view: npm's three.js (below); the viewer's browser test
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Debian's nodejs comes without npm (package npm); a nodejs from elsewhere may carry its own.
command -v npm >/dev/null 2>&1 || missing+=(npm)
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# The viewer's JavaScript, pinned by scripts/viewer/package-lock.json: three.js (inlined into
# view.html) and playwright-core (the browser test). node_modules is reinstalled only when the
# lock file changed since the last install.
viewer="$(cd "$(dirname "$0")" && pwd)/viewer"
if ! cmp -s "$viewer/package-lock.json" "$viewer/node_modules/.coplan-installed-lock"; then
  echo "install-deps: npm ci in $viewer"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$viewer/package-lock.json" "$viewer/node_modules/.coplan-installed-lock"
else
  echo "install-deps: $viewer/node_modules up to date"
fi
