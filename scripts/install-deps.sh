#!/usr/bin/env bash
# Installs every Debian package skelnav needs to build, test, benchmark and view.
# Idempotent: packages already present are skipped; `apt-get update` runs at most
# once, and only when something must be installed.
set -euo pipefail

packages=(
  # build
  build-essential cmake pkg-config
  # image I/O (Debian's ITK 5.2 CMake config also needs the GDCM tools)
  libinsighttoolkit5-dev libgdcm-tools libgdcm-dev
  # formats and command line
  nlohmann-json3-dev libcli11-dev libpng-dev zlib1g-dev libdeflate-dev libisal-dev
  # tests and micro-benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # navigator: windows, OpenGL, Dear ImGui; headless runs under Xvfb + Mesa
  libsdl2-dev libimgui-dev libstb-dev libgl-dev libgl1-mesa-dri xvfb xauth
  # movies
  ffmpeg
  # peers for side-by-side benchmarks and accuracy comparisons (Debian's python3)
  python3 python3-numpy python3-scipy python3-skimage python3-vtk9 python3-nibabel
  pybind11-dev python3-dev python3-pytest python3-networkx python3-distributed  # Python module (python/): bindings, tests, graphs, batch on Dask
  python3-pydicom libbz2-dev  # readers: conformance tests' DICOM files (pydicom), NRRD bzip2 data
  clang-14 libclang-rt-14-dev  # fuzzing (make fuzz): libFuzzer with AddressSanitizer and UBSan
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
