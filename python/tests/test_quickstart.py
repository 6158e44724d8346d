"""The quickstart example runs as written, and never replaces a file that exists."""

import importlib.util
import subprocess
import sys

from conftest import ROOT


def test_quickstart_runs(tmp_path):
    mine = tmp_path / "quickstart-belief.png"
    mine.write_bytes(b"not the example's")
    out = subprocess.run(
        [sys.executable, str(ROOT / "python" / "examples" / "quickstart.py"), "--rounds", "3"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    evois = [float(line.split()[2].rstrip(",")) for line in lines if line.startswith(("greedy: EVOI", "query-projection: EVOI"))]
    assert len(evois) == 2 and all(e > 0 for e in evois)
    assert sum(line.strip().startswith("round ") for line in lines) == 3
    assert mine.read_bytes() == b"not the example's"
    if importlib.util.find_spec("matplotlib"):
        assert (tmp_path / "quickstart-belief-1.png").read_bytes().startswith(b"\x89PNG")
    else:
        assert "matplotlib is not installed" in out.stdout
