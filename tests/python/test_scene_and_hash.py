"""Scenes from Python: the same validation as the CLI, and stepping from Python reproduces `molten run`
bit for bit (the run manifest records molten::stateHash of the final double-precision state)."""
import json
import os
import subprocess

import molten
import pytest

CASES = [("lava_blob_incline.json", 6), ("seed_lava.json", 12)]


@pytest.mark.parametrize("name,frames", CASES)
def test_python_stepping_matches_molten_run(scenes_dir, molten_binary, tmp_path, name, frames):
    path = os.path.join(scenes_dir, name)
    out = tmp_path / "cli"
    run = subprocess.run([molten_binary, "run", path, "-o", str(out), "--frames", str(frames), "--threads", "2"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    sim = molten.Simulation(molten.load_scene(path))
    for _ in range(frames):
        report = sim.advance_frame()
    assert report["particles"] == manifest["frames"][-1]["particles"] > 0
    assert f"{sim.state_hash():016x}" == manifest["state_hash"]


def test_scene_run_writes_the_same_cache_as_the_cli(scenes_dir, tmp_path):
    path = os.path.join(scenes_dir, "lava_blob_incline.json")
    seen = []
    summary = molten.load_scene(path).run(str(tmp_path / "py"), frames=4, threads=2,
                                          progress=lambda p: seen.append(p["frame"]))
    assert summary["status"] == "complete" and summary["frames_written"] == 4
    assert seen == [1, 2, 3, 4]
    sim = molten.Simulation(molten.load_scene(path))
    for _ in range(4):
        sim.advance_frame()
    manifest = json.loads((tmp_path / "py" / "manifest.json").read_text())
    assert manifest["state_hash"] == f"{sim.state_hash():016x}"


def test_progress_returning_false_stops_the_run(scenes_dir, tmp_path):
    scene = molten.load_scene(os.path.join(scenes_dir, "lava_blob_incline.json"))
    summary = scene.run(str(tmp_path / "stop"), frames=5, progress=lambda p: p["frame"] < 2)
    assert summary["status"] == "interrupted" and summary["frames_written"] == 2


def test_bad_scenes_raise_the_library_message(scenes_dir, tmp_path):
    path = os.path.join(scenes_dir, "seed_lava.json")
    with pytest.raises(molten.Error, match=r"seed_lava.json: model.radius: must be > 0"):
        molten.load_scene(path, ["model.radius=-1"])
    with pytest.raises(molten.Error, match="missing.json"):
        molten.load_scene(str(tmp_path / "missing.json"))
    with pytest.raises(molten.Error, match=r"inline: .*unknown key"):
        text = json.loads(open(path).read())
        text["bogus"] = 1
        molten.parse_scene(json.dumps(text), "inline")
    assert isinstance(molten.Error("x"), ValueError)
    plain = open(path).read().rstrip().rstrip("}")
    with pytest.raises(molten.Error, match=r"inline: name: duplicate key"):
        molten.parse_scene(plain + ', "name": "again"}', "inline")
    with pytest.raises(molten.Error, match=r"inline: zzz.*nested deeper than 64 levels"):
        molten.parse_scene(plain + ', "zzz": ' + "[" * 100000 + "]" * 100000 + "}", "inline")


def test_run_into_another_cache_needs_overwrite(scenes_dir, tmp_path):
    scene = molten.load_scene(os.path.join(scenes_dir, "lava_blob_incline.json"))
    out = str(tmp_path / "cache")
    scene.run(out, frames=3)
    with pytest.raises(molten.Error, match=r"holds another cache \(3 frames of .*overwrite"):
        scene.run(out, frames=1)
    summary = scene.run(out, frames=1, overwrite=True)
    assert summary["frames_written"] == 1 and summary["warnings"] == []
    assert sorted(p.name for p in (tmp_path / "cache").iterdir()) == ["checkpoint.bin", "frame_0001.ply", "manifest.json"]


def test_parse_scene_accepts_what_load_scene_accepts(scenes_dir):
    path = os.path.join(scenes_dir, "seed_lava.json")
    scene = molten.parse_scene(open(path).read(), path)
    assert (scene.name, scene.dimension, scene.model, scene.fps, scene.substeps) == ("seed_lava", 3, "seed_field", 24.0, 4)


def test_probe_reads_the_front_of_a_release(scenes_dir, tmp_path):
    out = tmp_path / "release"
    scene = molten.load_scene(os.path.join(scenes_dir, "lava_release_2d.json"))
    assert scene.run(str(out), frames=3)["status"] == "complete"
    rows = molten.probe(str(out))
    manifest = json.loads((out / "manifest.json").read_text())
    assert [r["frame"] for r in rows] == [1, 2, 3]
    assert [r["particles"] for r in rows] == [f["particles"] for f in manifest["frames"]]
    assert [r["time"] for r in rows] == [f["time"] for f in manifest["frames"]]
    # The block's face starts at x = 0.2 m (spacing 0.01 m) and the front never retreats.
    assert abs(rows[0]["front"] - 0.2) < 0.01
    assert all(b["front"] >= a["front"] - 0.005 for a, b in zip(rows, rows[1:]))
    with pytest.raises(molten.Error, match="axis"):
        molten.probe(str(out), axis="w")
    with pytest.raises(molten.Error, match="no such cache directory"):
        molten.probe(str(tmp_path / "nowhere"))


def test_checkpoint_every_and_the_stopped_frame(scenes_dir, tmp_path):
    scene = molten.load_scene(os.path.join(scenes_dir, "lava_blob_incline.json"))
    summary = scene.run(str(tmp_path / "every"), frames=5, checkpoint_every=2, progress=lambda p: p["frame"] < 3)
    assert summary["status"] == "interrupted" and summary["frames_written"] == 3
    assert summary["checkpoint_frame"] == 3  # a stopped frame always gets one
    manifest = json.loads((tmp_path / "every" / "manifest.json").read_text())
    assert manifest["checkpoint_every"] == 2 and manifest["checkpoint_frame"] == 3
    with pytest.raises(molten.Error, match="checkpoint_every"):
        scene.run(str(tmp_path / "bad"), frames=1, checkpoint_every=-1)
