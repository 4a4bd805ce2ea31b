#!/usr/bin/env bash
# Installs every Debian package handkin needs to build, test and run its demo.
# Idempotent: packages already present are left as they are. Run as root (or with sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev            # linear algebra, fixed-size types in the filters
  libceres-dev             # nonlinear least squares for the calibration (>= 2.1: ceres::Manifold)
  libyaml-cpp-dev          # recording.yaml, hand model, configs
  zlib1g-dev               # imu.csv.gz / reference.csv.gz, streamed
  libcli11-dev             # the handkin command line
  libfmt-dev               # message formatting
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev   # report figures
  libgtest-dev libgmock-dev  # unit tests
  libbenchmark-dev         # bench/
  python3 python3-yaml     # ../shared/tools/spec_check.py (format cross-check in tests)
  clang libclang-rt-14-dev # libFuzzer targets (scripts/fuzz.sh): clang 14 + libFuzzer runtime
  libasan8 libubsan1       # gcc's ASan/LSan + UBSan runtimes (scripts/sanitize.sh; come with gcc)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
