#!/usr/bin/env bash
# Installs what the tests need (Debian's chromium for the browser tests, the Python test
# extras) and runs every test, Rust and Python.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
  else
    echo "the browser tests need Debian's chromium package (apt-get install chromium)" >&2
  fi
fi
pip install -e ".[test]"
cargo test --workspace --release
# the four-lane ray casts are compiled only for AVX builds: test them too where the processor can
if grep -qw avx2 /proc/cpuinfo 2>/dev/null; then
  RUSTFLAGS="-C target-cpu=x86-64-v3" cargo test -p duet-core --release --lib --target-dir target/x86-64-v3
fi
python -m pytest
