#!/usr/bin/env bash
# Installs what the build and the tests need and is not on the machine yet.
# Idempotent: a second run on a set-up machine installs nothing and takes about a second.
# Needs root (or sudo) only when something is missing. Uses Debian's apt and the npm registry only.
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(
  cmake ninja-build g++ clang libclang-rt-14-dev   # build; clang for libFuzzer and the ASan + UBSan build
  libboost1.81-dev                                  # Boost.Beast / Asio (server)
  nlohmann-json3-dev libglm-dev libtinygltf-dev libsqlite3-dev
  libgtest-dev libgmock-dev libbenchmark-dev        # tests and benchmarks
  chromium                                          # the viewer's tests (driven by playwright-core)
  curl                                              # scripts and the deployment's health check
  libpq-dev                                         # PostgreSQL's client library (serve --store postgresql://)
  liburing-dev                                      # io_uring: the batched fan-out floor of `make load` (tests/load/floor)
  postgresql-15                                     # initdb/pg_ctl for the tests' throwaway clusters
  haproxy                                           # the load balancer the scale-out tests put in front
)
# Node.js and npm (JavaScript decoder tests, glTF validator, viewer tests): any install that
# provides both commands will do (a machine may carry a Node.js build that bundles npm, which
# Debian's separate npm package would conflict with).
# Python 3 (standard library only): scripts/make-music.py synthesises the bundled accompaniment
# for the music tests; any python3 on the PATH will do.
if ! command -v python3 >/dev/null 2>&1; then
  APT_PACKAGES+=(python3)
fi
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  APT_PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${APT_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm packages, per folder that has a package.json. `npm ci` follows the lock file exactly.
for dir in $(git ls-files '*package.json' 2>/dev/null | grep -v node_modules | xargs -r -n1 dirname); do
  if [ ! -d "$dir/node_modules" ] || [ "$dir/package-lock.json" -nt "$dir/node_modules/.package-lock.json" ]; then
    echo "setup: npm ci in $dir"
    (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error)
  fi
done
