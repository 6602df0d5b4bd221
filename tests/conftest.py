import os
import subprocess
import sys

import pytest


@pytest.fixture
def duet():
    """Runs the ``duet`` command line in a subprocess; returns the CompletedProcess."""

    def run(*args, check=False, env=None):
        proc = subprocess.run([sys.executable, "-m", "acoustic_duet", *map(str, args)],
                              capture_output=True, text=True, timeout=600,
                              env=None if env is None else {**os.environ, **env})
        if check and proc.returncode != 0:
            raise AssertionError(f"duet {' '.join(map(str, args))} failed:\n{proc.stderr}")
        return proc

    return run
