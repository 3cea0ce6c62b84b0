#!/usr/bin/env bash
# Prepares, on the development machine, what the GPU check on a lent NVIDIA machine needs
# (that machine has no network and no Rust): stripped release builds of `icedem` and of the
# GPU parity tests, packed in .device/builds.tar.gz, and the Vulkan loader's packages in .gl/ (the device tool's
# README). Both folders are ignored by git and travel with `carry: [".device", ".gl"]`.
# Then `tools/device/run.sh` runs there (docs/performance.md, "The H100 target").
set -euo pipefail
cd "$(dirname "$0")/../.."
grep -qx '/.device/' .git/info/exclude 2>/dev/null || echo /.device/ >>.git/info/exclude
grep -qx '/.gl/' .git/info/exclude 2>/dev/null || echo /.gl/ >>.git/info/exclude
rm -rf .device && mkdir -p .device
cargo build --release -p icedem-cli
cp target/release/icedem .device/icedem
# The parity tests as executables (cargo prints each one's path).
cargo test --release -p icedem-gpu --no-run --message-format=json 2>/dev/null |
    python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"].startswith("parity_"):
        print(m["executable"])' |
    while read -r exe; do
        name=$(basename "$exe" | sed 's/-[0-9a-f]*$//')
        cp "$exe" ".device/$name"
    done
strip .device/*
# One gzip archive (about 40 MB; the raw builds, 95 MB, exceed the device tool's 64 MiB).
tar -czf /tmp/icedem-device.tar.gz -C .device .
rm -f .device/*
mv /tmp/icedem-device.tar.gz .device/builds.tar.gz
if ! ls .gl/*.deb >/dev/null 2>&1; then
    mkdir -p .gl /tmp/amd64/partial
    o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
    # shellcheck disable=SC2086
    apt-get $o update -qq
    # shellcheck disable=SC2086
    (cd .gl && apt-get $o download libvulkan1)
fi
du -sh .device .gl
