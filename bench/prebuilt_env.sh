# Sourced by the device scripts that run binaries built on the development machine (run_gpu_prebuilt.sh,
# ab_gpu.sh), with ROOT set to the repository: the /work/main link (the binaries were configured there: models and
# test data are looked up there), P = the prebuilt build folder, and the library path (the dependency prefix of
# build-tsdf-benchdeps, the CUDA toolkit, and the cuDNN / cuBLAS / runtime wheels where python has them).
[ -e /work/main ] || { mkdir -p /work && ln -s "$ROOT" /work/main; }
P=$ROOT/build-gpu-prebuilt
LP=$ROOT/build-tsdf-benchdeps/lib/x86_64-linux-gnu:/usr/local/cuda/lib64:/usr/local/cuda/lib
for m in cudnn cublas cuda_runtime; do
  d=$(python3 -c "import nvidia.$m as x; print(list(x.__path__)[0])" 2>/dev/null) && [ -d "$d/lib" ] && LP=$LP:$d/lib
done
export LD_LIBRARY_PATH=$LP${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
