#!/usr/bin/env bash
# Builds the GPU bundle on a development machine (clang-16; no GPU needed) for perf/gpu_check.sh:
# the odem binary and the device-side tests built for ODEM_OFFLOAD=nvptx (sm_90), the shared
# libraries they load (libomp, libomptarget and its CUDA plugin from /usr/lib/llvm-16/lib, HDF5,
# ...) and the 50,000-grain reference bed (../shared/beds). The bundle is self-contained: copy the
# folder (the device tool's `carry`) to a GPU machine that has the CUDA driver and nothing else.
# Such a machine has no MPI runtime (Open MPI's MPI_Init needs its plugins and orted), so the
# bundle is the single-process build, ODEM_MPI=OFF, in a build folder of its own
# (build/PRESET-bundle: build/PRESET keeps the preset's MPI build).
#
# Usage: perf/gpu_bundle.sh [--preset nvptx|nvptx-gcc|host-device] [OUT]
#                                                         (default: nvptx, build/gpu-bundle)
# `--preset nvptx-gcc` bundles the GCC 12 build (libgomp's nvptx plugin), `--preset host-device`
# the emulated-device build, to prove the bundle and perf/gpu_check.sh on a machine without a GPU.
# Everything travels packed, as bundle.tar.xz: clang's libomptarget needs libLLVM (118 MB) and
# the nvptx binaries are ~19 MB, while the device tool carries at most 64 MiB (packed: ~50 MB).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=nvptx
out=build/gpu-bundle
while [ $# -gt 0 ]; do
  case "$1" in
    --preset) preset=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) out=$1; shift ;;
  esac
done
case "$preset" in
  nvptx) plugins=(/usr/lib/llvm-16/lib/libomptarget.rtl.cuda*.so*) ;;
  nvptx-gcc) plugins=(/usr/lib/x86_64-linux-gnu/libgomp-plugin-nvptx.so*) ;;
  host-device) plugins=(/usr/lib/llvm-16/lib/libomptarget.rtl.x86_64*.so*) ;;
  *) echo "gpu_bundle: --preset must be nvptx, nvptx-gcc or host-device (got '$preset')" >&2; exit 2 ;;
esac
bed=../shared/beds/bed_50000.txt
[ -f "$bed" ] || { echo "gpu_bundle: $bed not found (the reference beds of ../shared)" >&2; exit 2; }
# The tests that run on the device: where the kernel regions run (fails if one ran on the host),
# contact laws against theory, rolling, energy, bonds, and the neighbour list against brute force
# (none of them needs the source tree at run time but the two-sphere example, bundled as
# cases/examples/two_spheres.toml beside the binaries' source path is not: see gpu_check.sh).
tests=(test_unit_execution_device test_physics_chung_ooi test_physics_rolling test_physics_energy
       test_physics_bonds test_unit_neighbors)

build="build/${preset}-bundle"
cmake --preset "$preset" -B "$build" -DODEM_TESTS=ON -DODEM_MPI=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target odem "${tests[@]}"

rm -rf "$out"
mkdir -p "$out/bin" "$out/lib" "$out/data"
cp "$build/odem" "$out/bin/"
for t in "${tests[@]}"; do cp "$build/tests/$t" "$out/bin/"; done
# Every shared library the binaries and the offload plugin load except the C runtime and the
# CUDA driver (those come with the GPU machine); the plugin itself is loaded by name at run time.
cp -L "${plugins[@]}" "$out/lib/"
for f in "$out"/bin/* "$out"/lib/*; do
  ldd "$f" | awk '$2 == "=>" && $3 ~ /^\// {print $3}'
done | sort -u | while read -r lib; do
  case "$(basename "$lib")" in
    libc.so*|libm.so*|libdl.so*|libpthread.so*|librt.so*|ld-linux*|libcuda.so*) ;;
    *) cp -L "$lib" "$out/lib/" ;;
  esac
done
cp "$bed" "$out/data/"
cat > "$out/BUNDLE.txt" <<TXT
preset $preset
commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- kernels host CMakeLists.txt || echo "+local changes")
built $(date -u +%Y-%m-%dT%H:%MZ) on $(hostname)
TXT
tar -C "$out" -cf - bin lib data | xz -T0 -6 > "$out/bundle.tar.xz"
rm -r "$out/bin" "$out/lib" "$out/data"
du -sh "$out"
