#!/usr/bin/env bash
# nets-gpu: fills .nets-gpu-dev (git-ignored through .git/info/exclude) for bench/run_nets_gpu.sh on the GPU machine:
#   prefix/  google-benchmark and CLI11 from this Debian machine's libbenchmark-dev / libcli11-dev (the GPU image has
#            neither; .device brings Eigen, nlohmann-json and GoogleTest)
#   bin/     test_nets_cuda and a dss_bench holding only the CUDA nets benchmarks, from a build folder configured as the
#            device needs (-DDSS_WITH_PCL=OFF -DDSS_WITH_OPENCV=OFF -DDSS_WITH_ONEDNN=OFF -DCMAKE_CUDA_ARCHITECTURES=90)
# dss_bench is linked by hand from bench_nets_cuda.cpp.o: the full dss_bench does not link when pcl_dss_features and
# pcl_dss_nets are both in it (both define pcl::dss::floatToHalf / halfToFloat).
# Usage: bash bench/pack_nets_gpu_dev.sh <build folder>
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
B=$(cd "${1:?usage: pack_nets_gpu_dev.sh <build folder>}" && pwd)
D=$ROOT/.nets-gpu-dev
grep -qx '/.nets-gpu-dev/' "$ROOT/.git/info/exclude" 2>/dev/null || echo '/.nets-gpu-dev/' >>"$ROOT/.git/info/exclude"
L=/usr/lib/x86_64-linux-gnu
mkdir -p "$D/prefix/include" "$D/prefix/lib/x86_64-linux-gnu/cmake" "$D/bin"
cp -r /usr/include/CLI /usr/include/benchmark "$D/prefix/include/"
cp -a "$L"/libbenchmark* "$D/prefix/lib/x86_64-linux-gnu/"
cp -r "$L/cmake/benchmark" "$D/prefix/lib/x86_64-linux-gnu/cmake/"
cmake --build "$B" -j2 --target test_nets_cuda samples/dss_bench/CMakeFiles/dss_bench.dir/bench_nets_cuda.cpp.o
CUDA_LIB=${CUDA_LIB:-/usr/local/cuda/lib}
c++ -O3 "$B/samples/dss_bench/CMakeFiles/dss_bench.dir/bench_nets_cuda.cpp.o" -o "$D/bin/dss_bench" \
  "$B/nets/src/libpcl_dss_nets.a" $(ls "$B/pcl_dss/gpu/libpcl_dss_gpu.a" 2>/dev/null) \
  "$B/pcl_dss/common/libpcl_dss_common.a" "$L/libbenchmark_main.a" \
  "$L/libbenchmark.so.1.7.1" -fopenmp -lpthread -L"$CUDA_LIB" -lcublas -lcublasLt -lcudnn -lcudart \
  -Wl,-rpath,"$CUDA_LIB" -lrt -ldl
cp "$B/test/nets/test_nets_cuda" "$D/bin/"
# the source folder the binaries were configured in (they look models/ up there): run_nets_gpu.sh links it
sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$B/CMakeCache.txt" >"$D/bin/source_dir"
ls -la "$D/bin"
