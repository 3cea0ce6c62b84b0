#!/usr/bin/env bash
# The GPU check on a lent NVIDIA machine, run from the repository root with .device and .gl
# carried (tools/device/prepare.sh made them): the device, the GPU parity tests on it, then
# the bench at 10⁵ to 10⁷ particles (SIZES, STEPS override). Everything it prints is also
# written under $OUT.
set -uo pipefail
out=${OUT:-/tmp/out}
mkdir -p "$out"
for f in .gl/*.deb; do dpkg -x "$f" /; done
ldconfig
bin=/tmp/icedem-device
mkdir -p "$bin" && tar -xzf .device/builds.tar.gz -C "$bin" || exit 1
# The NVIDIA driver's Vulkan manifest where the loader does not look by itself.
icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
if [ -e "$icd" ] && ! ls /usr/share/vulkan/icd.d/nvidia_icd*.json /etc/vulkan/icd.d/nvidia_icd*.json >/dev/null 2>&1; then
    export VK_DRIVER_FILES=$icd
fi
export WGPU_BACKEND=vulkan ICEDEM_REQUIRE_GPU=1
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-$(mktemp -d)}
{
    nvidia-smi --query-gpu=name,memory.total,clocks.max.memory,driver_version --format=csv
    for t in "$bin"/parity_*; do
        echo "== $t"
        timeout 120 "$t" --test-threads 1 2>&1 | grep -E '^test |test result|panicked' || echo "$t: exit $?"
    done
    echo "== bench"
    timeout 360 "$bin"/icedem bench --backend gpu --particles "${SIZES:-1e5,1e6,4e6,1e7}" --steps "${STEPS:-1000}"
} 2>&1 | tee "$out/device-check.txt"
