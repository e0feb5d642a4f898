"""Every error path: bad shapes and types, invalid fields (the CLI's very messages), missing files."""

import copy
import json

import numpy as np
import pytest

import hindsight as hs
from conftest import run_cli


@pytest.fixture()
def doc(minimal_scene_path):
    """docs/examples/minimal_scene.json as a dict, to break."""
    return json.loads(minimal_scene_path.read_text())


def cli_error(tmp_path, doc, name="bad.json"):
    """The one line `hindsight score` prints for this document (without "hindsight: error: ")."""
    path = tmp_path / name
    path.write_text(json.dumps(doc, indent=1))  # one document, not JSON Lines
    done = run_cli("score", path, "--quiet", check=False)
    assert done.returncode != 0
    line = done.stderr.strip().splitlines()[-1]
    prefix = "hindsight: error: "
    assert line.startswith(prefix), line
    return str(path), line[len(prefix) :]


# -- the classes ------------------------------------------------------------


def test_error_classes_are_the_standard_ones_too():
    assert issubclass(hs.InvalidInput, ValueError) and issubclass(hs.InvalidInput, hs.Error)
    assert issubclass(hs.IoError, OSError) and issubclass(hs.IoError, hs.Error)
    assert issubclass(hs.Unavailable, RuntimeError)


def test_a_field_error_is_parsed_into_its_parts():
    e = hs.InvalidInput('demo.json: scene "truck-0007": replans[3].executed = 120: must be in [0, 100)')
    assert (e.source, e.scene, e.field, e.value, e.rule) == (
        "demo.json",
        "truck-0007",
        "replans[3].executed",
        "120",
        "must be in [0, 100)",
    )
    quoted = hs.InvalidInput('x.json: scene "s": agents[1].id = "a: b": duplicate agent id')
    assert (quoted.field, quoted.value, quoted.rule) == ("agents[1].id", '"a: b"', "duplicate agent id")
    other = hs.InvalidInput('b.jsonl:3: scene "t": duplicate scene id (also at demo.json)')
    assert other.field is None
    assert str(other) == 'b.jsonl:3: scene "t": duplicate scene id (also at demo.json)'


# -- invalid logs: the CLI's messages ----------------------------------------


def breaks(doc, edit):
    broken = copy.deepcopy(doc)
    edit(broken)
    return broken


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d["replans"][1].update(executed=5), "replans[1].executed"),
        (lambda d: d["replans"][0].update(step=-1), "replans[0].step"),
        (lambda d: d["replans"][0]["candidates"][2][4].pop(), "replans[0].candidates[2][4]"),
        (lambda d: d.pop("dt_s"), "dt_s"),
        (lambda d: d.update(dt_s=0), "dt_s"),
        (lambda d: d.update(seed=7.0), "seed"),
        (lambda d: d.update(format="hindsight.deployment/0"), "format"),
        (lambda d: d["agents"][1].update(id="ego"), "agents[1].id"),
        (lambda d: d["agents"][2].update(length_m="long"), "agents[2].length_m"),
        (lambda d: d["reward"]["params"].update(w_cullision=1), "reward.params.w_cullision"),
        (lambda d: d["replans"][0]["predictions"]["a1"]["probs"].pop(), "replans[0].predictions.a1.probs"),
        (lambda d: d["states"]["ego"].__setitem__(5, None), "states.ego[5]"),
    ],
)
def test_invalid_fields_raise_the_clis_message(tmp_path, doc, edit, field):
    broken = breaks(doc, edit)
    source, expected = cli_error(tmp_path, broken)
    with pytest.raises(hs.InvalidInput) as caught:
        hs.Scene.from_dict(broken, source=source)
    e = caught.value
    assert e.message == expected
    assert e.field == field
    assert e.source == source
    assert e.scene == "minimal-0001"


def test_the_same_errors_from_numpy_arrays(tmp_path, doc):
    broken = breaks(doc, lambda d: d["replans"][1].update(executed=5))
    _, expected = cli_error(tmp_path, broken)
    arrays = copy.deepcopy(broken)
    arrays["replans"][1]["candidates"] = np.array(arrays["replans"][1]["candidates"])
    arrays["replans"][1]["executed"] = np.int64(5)
    with pytest.raises(hs.InvalidInput) as caught:
        hs.Scene.from_dict(arrays)
    assert caught.value.message == expected.replace(str(tmp_path / "bad.json"), "<dict>")
    assert caught.value.field == "replans[1].executed"


def test_a_ragged_candidate_array_names_the_row(doc):
    doc["replans"][0]["candidates"] = np.zeros((3, 10, 3))
    with pytest.raises(hs.InvalidInput) as caught:
        hs.Scene.from_dict(doc)
    assert caught.value.field == "replans[0].candidates[0][0]"
    assert caught.value.rule == "must be a row of 4 numbers [x, y, heading, speed]"


def test_nan_is_refused_where_a_number_belongs(doc):
    doc["states"]["a1"] = np.array(doc["states"]["a1"], dtype=float)
    doc["states"]["a1"][3, 1] = np.nan
    with pytest.raises(hs.InvalidInput) as caught:
        hs.Scene.from_dict(doc)
    assert caught.value.field == "states.a1[3][1]"
    assert (caught.value.value, caught.value.rule) == ("nan", "must be a finite number")
    doc["dt_s"] = float("inf")
    doc["states"]["a1"][3, 1] = 0.0
    with pytest.raises(hs.InvalidInput, match=r"dt_s = inf: must be a finite number"):
        hs.Scene.from_dict(doc)


def test_a_row_of_nan_is_an_unobserved_row(doc):
    rows = np.array(doc["states"]["a1"], dtype=float)
    rows[4] = np.nan
    doc["states"]["a1"] = rows
    scene = hs.Scene.from_dict(doc)
    assert not scene.agent("a1").observed[4]
    assert scene.agent("a1").rows[4].tolist() == [0.0] * 4
    # ... but a NaN predicted reward (1-D) is not "absent"
    doc["replans"][0]["predicted_rewards"] = np.array([np.nan])
    with pytest.raises(hs.InvalidInput, match=r"predicted_rewards\[0\] = nan"):
        hs.Scene.from_dict(doc)


def test_python_types_that_are_not_json_are_type_errors(doc):
    with pytest.raises(TypeError, match="keys must be strings"):
        hs.Scene.from_dict({**doc, "states": {1: []}})
    with pytest.raises(TypeError, match="a set cannot be written"):
        hs.Scene.from_dict({**doc, "provenance": {"tags": {1, 2}}})
    with pytest.raises(TypeError, match="expected a dict"):
        hs.Scene.from_dict([doc])
    with pytest.raises(TypeError, match="complex"):
        hs.Scene.from_dict({**doc, "dt_s": np.array(1j)})


def test_nesting_is_bounded(doc):
    deep = []
    deep.append(deep)  # a list that holds itself
    with pytest.raises(hs.InvalidInput, match="nested deeper than 64 levels"):
        hs.Scene.from_dict({**doc, "extra": deep})


# -- bad arguments of the metric functions -----------------------------------


def test_metric_shapes_are_checked():
    with pytest.raises(hs.InvalidInput, match=r"rewards: expected \[K\] or \[N, K\].*got shape \(2, 3, 4\)"):
        hs.grm(np.zeros((2, 3, 4)), 0)
    with pytest.raises(hs.InvalidInput, match=r"executed: expected \[N\] = \[2\].*got shape \(3,\)"):
        hs.grm(np.zeros((2, 3)), np.array([0, 0, 0]))
    with pytest.raises(TypeError, match="integer array"):
        hs.rm(np.zeros((2, 3)), np.array([0.0, 1.0]))
    with pytest.raises(hs.InvalidInput, match=r"modes: expected \[M, H, 2\]"):
        hs.ade(np.zeros((3, 2)), [1.0], np.zeros((3, 2)))
    with pytest.raises(hs.InvalidInput, match=r"probs: expected \[M\] = \[2\]"):
        hs.ade(np.zeros((2, 3, 2)), [1.0], np.zeros((3, 2)))
    with pytest.raises(hs.InvalidInput, match=r"observed: expected \[H, 2\] = \[3, 2\]"):
        hs.fde(np.zeros((2, 3, 2)), [0.5, 0.5], np.zeros((4, 2)))
    with pytest.raises(hs.InvalidInput, match=r"mask: expected \[H\] = \[3\]"):
        hs.fde(np.zeros((2, 3, 2)), [0.5, 0.5], np.zeros((3, 2)), [1, 1])
    with pytest.raises(hs.InvalidInput, match=r"predicted_rewards: expected \[n\]"):
        hs.trfd(np.zeros((2, 2)), 0.0)


def test_metric_values_are_checked():
    with pytest.raises(hs.InvalidInput, match="executed = 3"):
        hs.grm([1.0, 2.0], 3)
    with pytest.raises(hs.InvalidInput, match=r"rewards\[1\]: .*executed = 5"):
        hs.grm(np.zeros((2, 3)), np.array([0, 5]))
    with pytest.raises(hs.InvalidInput, match="beta"):
        hs.grm([1.0, 2.0], 0, beta=-1.0)
    with pytest.raises(hs.InvalidInput, match="finite"):
        hs.rm([1.0, float("nan")], 0)
    with pytest.raises(hs.InvalidInput, match="at least one"):
        hs.choice_probabilities([])
    with pytest.raises(hs.InvalidInput):
        hs.min_ade(np.zeros((2, 3, 2)), [0.5, 0.5], np.zeros((3, 2)), k=0)
    with pytest.raises(hs.InvalidInput):
        hs.ade(np.zeros((2, 3, 2)), [-0.5, 0.5], np.zeros((3, 2)))
    with pytest.raises(hs.InvalidInput):
        hs.trfd([1.0], 0.0, p=1.0)
    with pytest.raises(TypeError, match="integer index"):
        hs.grm([1.0, 2.0], 1.5)
    with pytest.raises(TypeError, match="integer index"):
        hs.grm([1.0, 2.0], True)
    with pytest.raises(TypeError, match="numbers"):
        hs.grm(["a", "b"], 0)


# -- files and stores ----------------------------------------------------------


def test_missing_files_are_os_errors(tmp_path):
    missing = tmp_path / "missing.db"
    with pytest.raises(hs.IoError) as caught:
        hs.Store(missing)
    assert isinstance(caught.value, OSError) and str(missing) in str(caught.value)
    with pytest.raises(OSError):
        hs.score(missing)
    with pytest.raises(OSError):
        hs.read([tmp_path / "missing.jsonl"])
    with pytest.raises(OSError):
        hs.read_scores(tmp_path / "missing.csv")


def test_a_file_that_is_not_a_store_is_invalid(tmp_path):
    path = tmp_path / "text.db"
    path.write_text("hello")
    with pytest.raises(hs.InvalidInput, match="not a hindsight store"):
        hs.Store(path)


def test_store_misuse(example_store, tmp_path):
    with pytest.raises(ValueError, match="mode"):
        hs.Store(example_store, mode="w")
    store = hs.Store(example_store)
    with pytest.raises(KeyError, match="nosuch"):
        store["nosuch"]
    with pytest.raises(IndexError):
        store[len(store)]
    with pytest.raises(hs.IoError):  # read-only
        store.put(store[0], replace=True)
    store.close()
    with pytest.raises(ValueError, match="closed"):
        len(store)


def test_writing_refuses_duplicates_and_unknown_extensions(example_store, tmp_path):
    scenes = hs.read([example_store])
    with pytest.raises(hs.InvalidInput, match=r"must end in \.db"):
        hs.write(tmp_path / "x.txt", scenes)
    with pytest.raises(hs.InvalidInput, match="exactly one scene"):
        hs.write(tmp_path / "x.json", scenes[:2])
    with pytest.raises(hs.InvalidInput, match="given twice"):
        hs.write(tmp_path / "x.jsonl", [scenes[0], scenes[0]])
    target = tmp_path / "x.db"
    hs.write(target, scenes[:2])
    with pytest.raises(hs.InvalidInput, match="already stored"):
        hs.write(target, scenes[1:3])
    assert len(hs.Store(target)) == 2  # nothing of the refused call was written
    hs.write(target, scenes[1:3], replace=True)
    assert hs.Store(target).ids() == [s.scene for s in scenes[:3]]


def test_bad_score_files_are_invalid(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("# hindsight.scores/1 beta=1\nscene,grm_avg\na,x\n")
    with pytest.raises(hs.InvalidInput, match="s.csv"):
        hs.read_scores(path)


# -- scoring options ------------------------------------------------------------


def test_score_options_are_checked(example_store):
    with pytest.raises(hs.InvalidInput) as caught:
        hs.score(example_store, beta=-1.0)
    assert caught.value.field == "beta"
    with pytest.raises(hs.InvalidInput, match="min_k"):
        hs.score(example_store, min_k=0)
    with pytest.raises(hs.InvalidInput, match="trfd_p"):
        hs.score(example_store, trfd_p=1.0)
    with pytest.raises(hs.InvalidInput, match="threads"):
        hs.score(example_store, threads=-1)
    with pytest.raises(hs.InvalidInput, match="precision"):
        hs.score(example_store, precision="float16")
    with pytest.raises(hs.InvalidInput, match="nosuch"):
        hs.score(example_store, metrics="grm,nosuch")
    with pytest.raises(TypeError, match="not both"):
        hs.score([example_store, hs.read([example_store])[0]])
    with pytest.raises(TypeError, match="inputs"):
        hs.score(42)
    scene = hs.read([example_store])[0]
    with pytest.raises(hs.InvalidInput, match="unique"):
        hs.score([scene, scene])


def test_mine_and_compare_arguments_are_checked(example_store):
    table = hs.score(example_store)
    with pytest.raises(hs.InvalidInput, match="nosuch"):
        hs.mine(table, metric="nosuch")
    with pytest.raises(hs.InvalidInput, match="top"):
        hs.mine(table, top=0)
    with pytest.raises(hs.InvalidInput):
        hs.mine(table, top=1.0)
    with pytest.raises(TypeError, match="bool"):
        hs.mine(table, top=True)
    with pytest.raises(hs.InvalidInput, match="median"):
        hs.mine(table, aggregate="median")
    with pytest.raises(hs.InvalidInput, match="no column \"scene\""):
        hs.mine({"grm_avg": np.zeros(3)})
    with pytest.raises(hs.InvalidInput, match="rows"):
        hs.mine({"scene": np.array(["a", "b"]), "grm_avg": np.zeros(3)})
    no_ade = hs.score(example_store, metrics="grm")
    with pytest.raises(hs.InvalidInput, match="ade_avg"):
        hs.mine(no_ade, metric="ade")
    with pytest.raises(hs.InvalidInput, match="not one of the compared"):
        hs.compare(table, only=["grm-nosuch"])
    with pytest.raises(hs.InvalidInput, match="A-B"):
        hs.compare(table, only=["grm"])
