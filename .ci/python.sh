#!/usr/bin/env bash
# CI for the Python package (crates/icedem-py, docs/python.md): a fresh virtual environment
# built from the repository, the package installed into it with pip as a user would, its
# pytest tests (the CLI comparisons against the icedem binary built here), and the example
# notebook executed with nbclient so that it stays true.
#
# The package is built with the workspace's dev profile (opt-level 2, as the Rust tests):
# a plain `pip install ./crates/icedem-py` builds the release profile, several minutes more
# on 2 cores, with the same behaviour. Cargo's target folder is the workspace's (or
# $CARGO_TARGET_DIR), so what `cargo test` built is reused.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v cargo >/dev/null || { echo "cargo not found" >&2; exit 1; }
command -v python3 >/dev/null || { echo "python3 not found" >&2; exit 1; }
target="${CARGO_TARGET_DIR:-$PWD/target}"
venv="${ICEDEM_VENV:-$target/python-ci-venv}"

rm -rf "$venv"
python3 -m venv "$venv"
py="$venv/bin/python"
"$py" -m pip install -q --upgrade pip
"$py" -m pip install -q pytest numpy pandas tqdm matplotlib nbclient nbformat ipykernel
MATURIN_PEP517_ARGS="--profile dev" "$py" -m pip install -q ./crates/icedem-py
"$py" -c 'import icedem; print("icedem", icedem.__version__, "from", icedem.__file__)'

# The binary the tests compare with (skipped without it; here it must be there). After
# `cargo test --workspace` (.ci/run) it is built already, with the workspace's features; a
# `cargo build -p icedem-cli` of its own would resolve other features and rebuild the GUI
# stack, minutes on 2 cores.
if ! [ -x "$target/debug/icedem" ]; then
    cargo build -q --workspace --bins
fi
export ICEDEM_BIN="$target/debug/icedem"
# Run from outside the source tree, so that the installed package is what is imported.
(cd "$(mktemp -d)" && "$py" -m pytest -q -p no:cacheprovider "$OLDPWD/crates/icedem-py/tests")

"$py" - <<'PY'
import nbclient, nbformat
nb = nbformat.read("examples/cone-load.ipynb", as_version=4)
nbclient.NotebookClient(nb, timeout=600, kernel_name="python3").execute()
print("examples/cone-load.ipynb: executed")
PY
