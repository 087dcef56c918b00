import os
import subprocess
import sys
from pathlib import Path

import pytest

from omnimanip_cli.artifacts.lock import RunLock
from omnimanip_cli.errors import LockedError


def test_second_holder_is_refused_with_pid(tmp_path: Path) -> None:
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (tmp_path / ".lock").write_text(str(holder.pid))
        with pytest.raises(LockedError, match=f"pid {holder.pid}"):
            RunLock(tmp_path).acquire()
    finally:
        holder.kill()
        holder.wait()


def test_stale_lock_is_taken_over(tmp_path: Path) -> None:
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (tmp_path / ".lock").write_text(str(dead.pid))
    with RunLock(tmp_path) as lock:
        assert lock.holder() == os.getpid()
    assert not (tmp_path / ".lock").exists()
