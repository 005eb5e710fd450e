#!/usr/bin/env bash
# Installs, from Debian's packages, whatever the build needs and is missing. Idempotent:
# when everything is present it only checks and returns.
set -euo pipefail
packages=(cmake ninja-build g++ libeigen3-dev libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
          libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox ccache
          pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
          slurm-wlm munge  # a local Slurm for the test slurm.campaign_4_shards
          pkgconf coinor-libipopt-dev)  # IPOPT for the SQP cross-check (tests/crosscheck/)
# Paths that need more (scripts/fuzz.sh: clang, libFuzzer) name it in UUVMPC_EXTRA_PACKAGES.
read -r -a extra <<< "${UUVMPC_EXTRA_PACKAGES:-}"
packages+=("${extra[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "bootstrap: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
