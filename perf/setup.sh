#!/usr/bin/env bash
# Installs what the perf/ tools need beyond tests/setup.sh, on Debian 12 (as root, or through
# sudo): valgrind (perf/check callgrind), GNU time (/usr/bin/time -v in perf/bed_benchmark.sh),
# Google Benchmark (odem_micro). CI does not run it.
set -euo pipefail
packages=(valgrind time libbenchmark-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "perf/setup: all packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "perf/setup: installing ${missing[*]}"
$sudo apt-get update -q
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
