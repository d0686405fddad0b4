#!/usr/bin/env bash
# Installs what odem needs to build, test and plot on Debian 12 (as root, or through sudo).
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  clang-16 libomp-16-dev clang-tools-16          # host-device and nvptx offload builds
  libclang-rt-16-dev                             # clang-16's sanitizer and libFuzzer runtimes (fuzz preset)
  gcc-12-offload-nvptx                           # the GCC nvptx build (nvptx-gcc preset)
  libeigen3-dev libhdf5-dev hdf5-tools libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopenmpi-dev openmpi-bin                     # ODEM_MPI (issue 24: one case on several ranks)
  libhdf5-openmpi-dev                            # parallel HDF5: snapshots written by every rank
  python3-h5py python3-matplotlib python3-numpy  # figures; use /usr/bin/python3
  paraview python3-paraview xvfb xauth libgl1-mesa-dri  # the ParaView test (pvbatch under xvfb-run)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "setup: installing ${missing[*]}"
$sudo apt-get update -q
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
