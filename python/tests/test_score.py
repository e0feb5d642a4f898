"""Scores from Python are the CLI's, bit for bit (float64 bits, NaN where NaN)."""

import json
import math
import struct
import threading
import time

import numpy as np
import pytest

import hindsight as hs
from conftest import run_cli


def bits(x):
    return struct.pack("<d", x)


def assert_table_is_the_clis(table, path, key="scenes"):
    """Every cell of the CLI's JSON table `path` against `table`, bitwise.

    The CLI writes doubles in their shortest round-trip form, which Python's
    json reads back exactly.
    """
    ref = json.loads(path.read_text())
    rows = ref[key]
    assert list(table) == ["scene"] + (["replan", "step"] if key == "rows" else []) + ref["columns"]
    assert table["scene"].tolist() == [r["scene"] for r in rows]
    if key == "rows":
        assert table["replan"].tolist() == [r["replan"] for r in rows]
        assert table["step"].tolist() == [r["step"] for r in rows]
    compared = 0
    for column in ref["columns"]:
        ours = table[column]
        assert ours.dtype == np.float64 and ours.shape == (len(rows),)
        for i, row in enumerate(rows):
            theirs = row["values"][column]
            if theirs is None:
                assert math.isnan(ours[i]), (column, i, ours[i])
            else:
                assert bits(ours[i]) == bits(theirs), (column, i, ours[i], theirs)
            compared += 1
    return compared


@pytest.fixture(scope="module")
def cli_scores(example_store, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli")
    run_cli("score", example_store, "--out", out / "s.json", "--steps", out / "st.json", "--quiet")
    run_cli("score", example_store, "--out", out / "s.csv", "--steps", out / "st.csv", "--quiet")
    return out


def test_every_column_is_the_clis_bit_for_bit(example_store, cli_scores):
    table, steps = hs.score(example_store, steps=True)
    assert assert_table_is_the_clis(table, cli_scores / "s.json") == 8 * 15
    assert assert_table_is_the_clis(steps, cli_scores / "st.json", key="rows") > 8 * 11
    assert table.params == json.loads((cli_scores / "s.json").read_text())["params"]
    assert table.summary["scenes"] == 8 and table.summary["precision"] == "float32"


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        (["--exact"], {"precision": "float64"}),
        (["--reference"], {"precision": "reference"}),
        (
            ["--metrics", "grm,ade", "--beta", "0.5", "--min-k", "2"],
            {"metrics": ["grm", "ade"], "beta": 0.5, "min_k": 2},
        ),
        (
            ["--metrics", "trfd,rm", "--trfd-p", "0.35", "--closed-loop"],
            {"metrics": "trfd,rm", "trfd_p": 0.35, "closed_loop": True},
        ),
    ],
)
def test_options_are_the_clis(example_store, tmp_path, cli_args, kwargs):
    outputs = ["--out", tmp_path / "s.json", "--steps", tmp_path / "st.json"]
    run_cli("score", example_store, *cli_args, *outputs, "--quiet")
    table, steps = hs.score(example_store, steps=True, **kwargs)
    assert assert_table_is_the_clis(table, tmp_path / "s.json") > 0
    assert assert_table_is_the_clis(steps, tmp_path / "st.json", key="rows") > 0
    assert list(table)[1:] == hs.scene_columns(kwargs.get("metrics", "all"), kwargs.get("closed_loop", False))


def test_several_inputs_are_the_clis(example_store, tmp_path):
    scenes = hs.read([example_store])
    hs.write(tmp_path / "a.db", scenes[:5])
    hs.write(tmp_path / "b.jsonl", scenes[5:])
    inputs = [tmp_path / "a.db", tmp_path / "b.jsonl"]
    run_cli("score", *inputs, "--out", tmp_path / "s.json", "--quiet")
    table = hs.score(inputs)
    assert assert_table_is_the_clis(table, tmp_path / "s.json") == 8 * 15
    assert table.params["source"] == f"{inputs[0]} {inputs[1]}"


def test_scenes_in_memory_score_like_the_store(example_store):
    from_store = hs.score(example_store)
    scenes = hs.read([example_store])
    from_scenes = hs.score(scenes)
    assert from_scenes.params["source"] == "<scenes>"
    for column in from_store:
        if column != "scene":
            assert from_store[column].tobytes() == from_scenes[column].tobytes(), column
    assert hs.score(scenes[3])["scene"].tolist() == [scenes[3].scene]
    assert hs.score(hs.Store(example_store))["grm_avg"].tobytes() == from_store["grm_avg"].tobytes()


def test_the_thread_count_does_not_change_a_bit(example_store):
    one, steps_one = hs.score(example_store, threads=1, steps=True)
    two, steps_two = hs.score(example_store, threads=2, steps=True)
    assert one.summary["threads"] == 1 and two.summary["threads"] == 2
    for column in one:
        if column != "scene":
            assert one[column].tobytes() == two[column].tobytes(), column
    for column in steps_one:
        if column != "scene":
            assert steps_one[column].tobytes() == steps_two[column].tobytes(), column


def test_a_table_is_a_dict_of_equal_length_columns(example_store):
    table, steps = hs.score(example_store, steps=True)
    for t in (table, steps):
        assert isinstance(t, dict)
        lengths = {len(v) for v in t.values()}
        assert len(lengths) == 1 and all(v.ndim == 1 for v in t.values())
        assert t["scene"].dtype == object
    assert steps["replan"].dtype == np.int64 and steps["step"].dtype == np.int64


def test_score_files_read_and_write_like_the_clis(example_store, cli_scores, tmp_path):
    table, steps = hs.score(example_store, steps=True)
    for name in ("s.json", "s.csv"):
        read = hs.read_scores(cli_scores / name)
        assert read.params == table.params
        for column in table:
            if column != "scene":
                assert read[column].tobytes() == table[column].tobytes(), (name, column)
        hs.write_scores(table, tmp_path / name)
        assert (tmp_path / name).read_bytes() == (cli_scores / name).read_bytes()
    for name in ("st.json", "st.csv"):
        read = hs.read_steps(cli_scores / name)
        assert read["step"].tolist() == steps["step"].tolist()
        hs.write_steps(steps, tmp_path / name)
        assert (tmp_path / name).read_bytes() == (cli_scores / name).read_bytes()


@pytest.mark.parametrize(
    "metric, top, aggregate",
    [("grm", 3, "mean"), ("rm", "0.5", "worst"), ("ade", 0.25, "mean"), ("trfd", 2, "mean")],
)
def test_mine_is_the_clis(example_store, cli_scores, tmp_path, metric, top, aggregate):
    out = tmp_path / "failures.txt"
    options = ["--metric", metric, "--top", top, "--aggregate", aggregate]
    run_cli("mine", cli_scores / "s.json", *options, "--out", out)
    mined = hs.mine(hs.score(example_store), metric=metric, top=top, aggregate=aggregate)
    assert mined["scene"].tolist() == out.read_text().split()
    assert mined["rank"].tolist() == list(range(1, len(mined["scene"]) + 1))
    assert mined.summary["num_scored"] == 8
    assert np.all(np.diff(mined["score"]) <= 0)


def test_compare_is_the_clis(example_store, cli_scores):
    printed = run_cli(
        "compare", cli_scores / "s.json", "--top", "3", "--only", "grm-rm", "--only", "ade-grm-rm"
    ).stdout.splitlines()
    result = hs.compare(hs.score(example_store), top=3, only=["grm-rm", "ade-grm-rm"])
    names = result["metrics"]
    assert names == ["grm", "rm", "ade", "fde", "minade", "minfde", "trfd"]
    for title, matrix in (("Overlap", result["overlap"]), ("Spearman", result["spearman"])):
        start = next(i for i, line in enumerate(printed) if line.startswith(title)) + 2
        for i, name in enumerate(names):
            cells = printed[start + i].split()
            assert cells[0] == name
            assert cells[1:] == [f"{v:.2f}" for v in matrix[i]], title
    for spec in ("grm-rm", "ade-grm-rm"):
        line = next(l for l in printed if l.startswith(spec + " ("))
        assert line.split(": ", 1)[1].split() == result["only"][spec].tolist()
    assert len(result["sets"]["grm"]) == 3 and len(result["sets"]["trfd"]) == 8


def test_scoring_releases_the_gil(example_store, tmp_path):
    """While one thread scores, another keeps running Python."""
    big = tmp_path / "big.db"
    run_cli("example", "--scenes", 24, "--out", big)
    done = threading.Event()
    took = []

    def work():
        start = time.perf_counter()
        hs.score(big, precision="reference", threads=1)
        took.append(time.perf_counter() - start)
        done.set()

    worker = threading.Thread(target=work)
    ticks = []
    worker.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
    worker.join()
    gaps = np.diff(ticks)
    assert took[0] > 0.1, "scoring was too quick to tell"
    # With the GIL held the main thread would stop for the whole call.
    assert gaps.max() < 0.5 * took[0], (gaps.max(), took[0])
