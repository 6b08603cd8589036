# Sourced by the device scripts that run binaries built on the development machine (run_gpu_prebuilt.sh,
# ab_gpu.sh), with ROOT set to this checkout (any folder): P = the prebuilt build folder (default
# $ROOT/build-gpu-prebuilt), the library path (the dependency prefix of build-tsdf-benchdeps, the CUDA toolkit, and
# the cuDNN / cuBLAS / runtime wheels where python has them), and the binaries' source folder: they look models and
# test data up under the folder they were configured in (DSS_SOURCE_DIR, read from P's CMakeCache.txt), so where
# that folder does not exist on this machine it becomes a link to ROOT.
P=${P:-$ROOT/build-gpu-prebuilt}
SRC=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$P/CMakeCache.txt" 2>/dev/null)
SRC=${SRC%/bench/tsdf_gpu} # bench/tsdf_gpu builds take the checkout two levels up
if [ -n "$SRC" ] && [ ! -e "$SRC" ]; then
  mkdir -p "$(dirname "$SRC")" && ln -s "$ROOT" "$SRC"
fi
LP=$ROOT/build-tsdf-benchdeps/lib/x86_64-linux-gnu:/usr/local/cuda/lib64:/usr/local/cuda/lib
for m in cudnn cublas cuda_runtime; do
  d=$(python3 -c "import nvidia.$m as x; print(list(x.__path__)[0])" 2>/dev/null) && [ -d "$d/lib" ] && LP=$LP:$d/lib
done
export LD_LIBRARY_PATH=$LP${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
