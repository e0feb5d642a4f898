"""python/examples/score_store.py, the worked example of docs/python.md, runs as documented."""

import importlib.util
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR

EXAMPLE = SOURCE_DIR / "python" / "examples" / "score_store.py"


def test_the_worked_example_runs(example_store, tmp_path):
    python = os.environ.get("HINDSIGHT_PYTHON", sys.executable)
    done = subprocess.run(
        [python, str(EXAMPLE), str(example_store), "--top", "3", "--out", str(tmp_path / "plots")],
        capture_output=True,
        text=True,
        cwd=tmp_path,
    )
    assert done.returncode == 0, done.stderr
    out = done.stdout
    assert re.search(r"^scored 8 scenes, 168 replans in \d+\.\d\d s$", out, re.M), out
    assert "the 3 highest-GRM scenes (of 8):" in out
    assert re.search(r"share of GRM's failures the others also find: grm 1\.00, rm ", out)
    if importlib.util.find_spec("matplotlib") is None:
        assert "matplotlib is not installed: no plots" in out
    else:
        assert (tmp_path / "plots" / "grm_hist.png").exists()
        assert (tmp_path / "plots" / "grm_vs_ade.png").exists()
    # the ADE recomputed from the scene's arrays is the scorer's
    ours, theirs = re.search(r"mean ADE (\S+) m \(the steps table: (\S+) m\)", out).groups()
    assert ours == theirs
