"""Stores and scenes: iteration, fields, zero-copy read-only views, dicts of arrays, writing."""

import gc
import json

import numpy as np
import pytest

import hindsight as hs
from conftest import run_cli


def test_store_is_a_sequence_of_scenes(example_store):
    with hs.Store(example_store) as store:
        ids = store.ids()
        assert len(store) == len(ids) == 8
        assert [s.scene for s in store] == ids
        assert store[0] == store[ids[0]]
        assert store[-1].scene == ids[-1]
        assert [s.scene for s in store[1:6:2]] == ids[1:6:2]
        assert ids[3] in store and "nosuch" not in store
        assert store[2].origin == str(example_store)
        assert "8 scenes" in repr(store)
    assert store.closed


def test_read_gives_the_stores_scenes(example_store):
    with hs.Store(example_store) as store:
        assert hs.read([example_store]) == list(store)
        assert hs.read(example_store) == list(store)  # one path, a pathlib.Path
        assert hs.read(str(example_store)) == list(store)


def test_the_minimal_scene_field_by_field(minimal_scene_path):
    doc = json.loads(minimal_scene_path.read_text())
    (scene,) = hs.read([minimal_scene_path])
    assert (scene.scene, scene.id, scene.dt_s, scene.seed) == ("minimal-0001", "minimal-0001", 0.1, 1)
    lanes = scene.map.lanes
    assert [l.id for l in lanes] == ["l0", "l1"]
    assert lanes[0].centerline.tolist() == [[-10.0, 0.0], [100.0, 0.0]]
    assert (lanes[0].left, lanes[0].right, lanes[0].successors) == ("l1", None, [])
    assert (lanes[0].speed_limit_mps, lanes[1].speed_limit_mps) == (13.9, None)
    assert scene.map.lane("l1").width_m == 3.6
    assert [a.id for a in scene.agents] == ["ego", "a1", "a2"]
    assert scene.ego.id == "ego" and scene.ego.is_ego and not scene.agents[1].is_ego
    a2 = scene.agent("a2")
    assert (a2.index, a2.type, a2.length_m, a2.width_m) == (2, "vehicle", 4.8, 1.9)
    assert a2.rows.shape == (30, 4) and a2.rows.dtype == np.float64
    assert a2.observed.dtype == np.bool_
    assert a2.observed.tolist() == [r is not None for r in doc["states"]["a2"]]
    assert a2.rows[12].tolist() == [0.0] * 4  # null in the file
    assert a2.rows[0].tolist() == doc["states"]["a2"][0]
    assert hs.Agent.columns == hs.STATE_COLUMNS == ("x_m", "y_m", "heading_rad", "speed_mps")
    assert hs.POINT_COLUMNS == ("x_m", "y_m")
    assert scene.reward.name == "tpp" and scene.reward.params == doc["reward"]["params"]
    replan = scene.replans[1]
    expected = doc["replans"][1]
    assert (replan.index, replan.step, replan.executed) == (1, expected["step"], expected["executed"])
    assert (replan.num_candidates, replan.horizon) == (3, 10)
    assert replan.candidates.shape == (3, 10, 4)
    assert replan.candidates.tolist() == expected["candidates"]
    assert replan.predicted_rewards.tolist() == expected["predicted_rewards"]
    prediction = replan.predictions[1]
    assert (prediction.agent, prediction.agent_id) == (2, "a2")
    assert prediction.probs.tolist() == expected["predictions"]["a2"]["probs"]
    assert prediction.modes.shape == (prediction.num_modes, 10, 2)
    assert prediction.modes.tolist() == expected["predictions"]["a2"]["modes"]
    assert scene.closed_loop == {} and scene.provenance == {}
    with pytest.raises(KeyError):
        scene.agent("nosuch")


def test_arrays_are_read_only_zero_copy_views_that_keep_the_scene_alive(example_store):
    store = hs.Store(example_store)
    scene = store[0]
    rows = scene.ego.rows
    again = scene.ego.rows
    assert rows.__array_interface__["data"][0] == again.__array_interface__["data"][0]
    assert not rows.flags.writeable and not rows.flags.owndata
    with pytest.raises(ValueError):
        rows[0, 0] = 1.0
    candidates = scene.replans[0].candidates
    assert not candidates.flags.writeable
    modes = scene.replans[0].predictions[0].modes
    copy = (rows.copy(), candidates.copy(), modes.copy())
    del scene, again
    store.close()
    del store
    gc.collect()
    assert np.array_equal(rows, copy[0]) and np.array_equal(candidates, copy[1])
    assert np.array_equal(modes, copy[2])


def test_a_scene_round_trips_through_a_dict_of_arrays(example_store):
    for scene in hs.Store(example_store):
        d = scene.to_dict()
        assert isinstance(d["states"]["ego"], np.ndarray) and d["states"]["ego"].flags.writeable
        assert hs.Scene.from_dict(d) == scene


def test_a_scene_built_from_numpy_arrays():
    horizon = 3
    ego = np.array([[i * 1.0, 0.0, 0.0, 10.0] for i in range(6)])
    human = np.array([[20.0 + 0.8 * i, 0.0, 0.0, 8.0] for i in range(6)])
    human[5] = np.nan  # not observed at step 5
    candidates = np.stack([ego[2 : 2 + horizon], ego[2 : 2 + horizon] * [0.98, 1, 1, 0.9]])
    modes = np.stack([human[2 : 2 + horizon, :2], human[2 : 2 + horizon, :2] - [0.2, 0.0]])
    doc = {
        "format": "hindsight.deployment/1",
        "scene": "numpy-0001",
        "dt_s": 0.1,
        "seed": 0,
        "map": {"lanes": [{"id": "l0", "centerline": np.array([[-10.0, 0.0], [60.0, 0.0]]), "width_m": 3.6}]},
        "agents": [
            {"id": "ego", "type": "vehicle", "length_m": 4.5, "width_m": 1.9, "ego": True},
            {"id": "h1", "type": "vehicle", "length_m": 4.2, "width_m": 1.8},
        ],
        "states": {"ego": ego, "h1": human},
        "reward": {"name": "tpp", "params": {"w_collision": 10}},
        "replans": [
            {
                "step": 1,
                "candidates": candidates,
                "executed": np.int32(0),
                "predictions": {"h1": {"probs": np.array([0.7, 0.3]), "modes": modes}},
                "predicted_rewards": np.array([-0.2, -0.3]),
            }
        ],
        "provenance": {"simulator": "test"},
    }
    scene = hs.Scene.from_dict(doc)
    assert scene.origin == "<dict>"
    assert scene.agent("h1").observed.tolist() == [True] * 5 + [False]
    assert np.array_equal(scene.replans[0].candidates, candidates)
    assert np.array_equal(scene.replans[0].predictions[0].modes, modes)
    assert scene.provenance == {"simulator": "test"}
    assert scene.reward.params == {"w_collision": 10.0}
    # the same scene through the JSON text the CLI would read
    assert hs.Scene.from_json(scene.to_json()) == scene
    assert hs.Scene.from_json(scene.to_json(indent=2)) == scene


def test_scenes_pickle_for_other_processes(example_store):
    import pickle

    scene = hs.Store(example_store)[2]
    again = pickle.loads(pickle.dumps(scene))
    assert again == scene and again.origin == scene.origin


def test_to_json_is_what_export_writes(example_store, tmp_path):
    out = tmp_path / "export.jsonl"
    run_cli("export", example_store, "--out", out)
    lines = out.read_text().splitlines()
    assert lines == [scene.to_json() for scene in hs.Store(example_store)]


def test_write_and_read_back_every_format(example_store, tmp_path):
    scenes = hs.read([example_store])
    hs.write(tmp_path / "all.jsonl", scenes)
    hs.write(tmp_path / "one.json", scenes[0])
    hs.write(tmp_path / "copy.db", scenes)
    assert hs.read([tmp_path / "all.jsonl"]) == scenes
    assert hs.read([tmp_path / "one.json"]) == scenes[:1]
    with hs.Store(tmp_path / "copy.db") as copy:
        assert list(copy) == scenes
        assert copy.check()["problems"] == []
    # the CLI reads what Python wrote
    checked = run_cli("check", tmp_path / "copy.db")
    assert "8 scenes, 8 verified" in checked.stdout + checked.stderr


def test_store_put_appends_scenes_and_dicts(example_store, tmp_path):
    scenes = hs.read([example_store])
    with hs.Store(tmp_path / "new.db", mode="a") as store:
        store.put(scenes[0])
        store.put([scenes[1].to_dict(), scenes[2]])
        assert store.ids() == [s.scene for s in scenes[:3]]
        store.put(scenes[0], replace=True)
        assert len(store) == 3
