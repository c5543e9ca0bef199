#!/usr/bin/env bash
# Installs the Debian packages fdem builds and tests with, if any is missing. As root it runs
# apt-get itself; otherwise it prints the exact command to run and stops.
set -euo pipefail
packages=(
  g++ make cmake pkg-config
  libgmsh-dev libvtk9-dev libeigen3-dev libyaml-cpp-dev libcgal-dev
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  googletest libgtest-dev libgmock-dev libbenchmark-dev
  xvfb  # the report's pictures render through X: HeadlessDisplay starts Xvfb
)
missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  exit 0
fi
cmd="apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}"
if [[ $(id -u) -ne 0 ]]; then
  echo "fdem needs these Debian packages: ${missing[*]}" >&2
  echo "run as root:  $cmd" >&2
  exit 1
fi
echo "installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
apt-get update -qq
DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
