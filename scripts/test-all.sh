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
# this checks the evaluation engine at every lane width the processor can run against its
# width of one lane, bit for bit (duet_core::engine)
cargo test --workspace --release
python -m pytest
