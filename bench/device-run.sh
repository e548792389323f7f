#!/bin/sh
# Runs on the lent accelerator machine, in the copy of the working tree the device tool makes
# (carry .device and dist; see bench/device-pack.sh): unpacks the Vulkan loader, node and
# dawn.node, then `bench/gpu.mjs` (the article's table with timestamp queries and the
# same-device write limit; no CPU peers: OpenSubdiv is not there) and `bench/tuning.mjs` (the
# adapter-chosen settings against the others) on the GPU Dawn finds, and
# leaves docs/benchmarks.md's GPU sections and the JSON under $OUT. Extra arguments go to
# `ccsubdiv bench` (e.g. --frames 20). CCSUBDIV_DEVICE_LOCAL=1 skips the loader (a dry run on
# a machine that has one).
set -eu
cd "$(dirname "$0")/.."
out=${OUT:-build/device}
mkdir -p "$out" /tmp/ccsubdiv
if [ "${CCSUBDIV_DEVICE_LOCAL:-0}" != 1 ]; then
  for f in .device/gl/*.deb; do dpkg -x "$f" /; done
  ldconfig
  icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
  if [ -f "$icd" ]; then export VK_DRIVER_FILES="$icd"; fi
fi
python3 - <<'PY'
import lzma, os, shutil
for src, dst in [('.device/node.xz', '/tmp/ccsubdiv/node'),
                 ('.device/node_modules/webgpu/dist/linux-x64/dawn.node.xz', '.device/node_modules/webgpu/dist/linux-x64/dawn.node')]:
    with lzma.open(src) as i, open(dst, 'wb') as o:
        shutil.copyfileobj(i, o)
os.chmod('/tmp/ccsubdiv/node', 0o755)
PY
[ -e node_modules ] || ln -s .device/node_modules node_modules
nvidia-smi -L 2>/dev/null || true
/tmp/ccsubdiv/node bench/gpu.mjs --models .device/models --no-peers "$@"
# The adapter-chosen settings (ring dispatch, threads per face, row runs) against the others.
/tmp/ccsubdiv/node bench/tuning.mjs --models .device/models
cp docs/benchmarks.md "$out/docs-benchmarks.md"
cp build/bench.json "$out/bench.json"
