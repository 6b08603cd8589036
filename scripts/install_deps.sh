#!/usr/bin/env bash
# Installs every build and test dependency of pcl_dss from Debian 12 packages (about a minute, 1.4 GB).
# CUDA 13 and cuDNN 9 are optional and not Debian packages: when nvcc is on the PATH or in /usr/local/cuda, the CUDA
# parts are built too (they run only where a GPU exists; their tests skip elsewhere).
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PKGS=(build-essential cmake ninja-build git pkg-config
      libeigen3-dev libpcl-dev libopencv-dev libboost-all-dev libdnnl-dev ocl-icd-opencl-dev
      nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev
      clang libclang-rt-14-dev)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install_deps: installing ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
# Optional, never needed by the library or CI: libtorch for dss_bench_torch (the RPN forward side by side with
# libtorch on the CPU). DSS_WITH_LIBTORCH=1 ./scripts/install_deps.sh installs it too (about 1 GB).
if [ "${DSS_WITH_LIBTORCH:-0}" = "1" ] && ! dpkg-query -W -f='${Status}' libtorch-dev 2>/dev/null | grep -q "install ok installed"; then
  echo "install_deps: installing the optional libtorch-dev" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libtorch-dev >/dev/null
fi
echo "install_deps: all dependencies present" >&2
