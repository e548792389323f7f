#!/bin/sh
# Packs into .device/ (git-ignored) what `ccsubdiv bench` needs on a lent accelerator machine,
# whose image has no Node, no npm package and no registry (the device tool's KINDS.md): this
# machine's node binary and Dawn's dawn.node, xz-compressed (about 30 MB: the tool carries at
# most 64 MiB), the webgpu package's loader, the article's four models and the Vulkan loader
# (libvulkan1, fetched with apt-get as the tool's README says). Then, with the device tool:
#
#   run  command: sh bench/device-run.sh     carry: [".device", "dist"]     timeout_s: 420
#
# bench/device-run.sh unpacks all this there and runs bench/gpu.mjs on the GPU; the tables and
# the JSON come back under $OUT (docs-benchmarks.md, bench.json). Usage: sh bench/device-pack.sh
set -eu
cd "$(dirname "$0")/.."
npm run --silent build
rm -rf .device
mkdir -p .device/node_modules/webgpu/dist/linux-x64 .device/models .device/gl
node_bin=$(command -v node)
xz -T2 -6 -c "$node_bin" > .device/node.xz
cp node_modules/webgpu/index.js node_modules/webgpu/package.json .device/node_modules/webgpu/
xz -T2 -6 -c node_modules/webgpu/dist/linux-x64/dawn.node > .device/node_modules/webgpu/dist/linux-x64/dawn.node.xz
for m in suzanne bigguy monsterfrog imrod; do cp "../shared/meshes/models/$m.obj" .device/models/; done
# The Vulkan loader for an amd64 machine, in a lists folder of its own (the device README's recipe).
lists=$(mktemp -d)
mkdir -p "$lists/partial"
o="-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=$lists"
apt-get $o update -qq
(cd .device/gl && apt-get $o download -qq libvulkan1)
rm -rf "$lists"
du -sh .device
