"""numpy round trips: zero-copy views of the ParticleSet, setters, ids, attributes, cache frames."""
import gc
import os

import molten
import numpy as np
import pytest


@pytest.fixture
def sim(scenes_dir):
    scene = molten.load_scene(os.path.join(scenes_dir, "lava_blob_incline.json"), ["time.frames=2"])
    s = molten.Simulation(scene)
    s.advance_frame()
    assert len(s) > 500  # the sphere fill: ~0.22 m radius at 0.04 m spacing
    return s


def test_views_are_zero_copy_and_write_through(sim):
    x = sim.positions
    assert x.shape == (len(sim), 3) and x.dtype == np.float64 and x.flags.c_contiguous
    assert np.shares_memory(x, sim.positions)
    before = sim.state_hash()
    x[0, 2] += 0.125  # written straight into the simulation's memory
    assert sim.positions[0, 2] == x[0, 2]
    assert sim.state_hash() != before
    x[0, 2] -= 0.125
    assert sim.state_hash() == before


def test_setters_copy_arrays_in_exactly(sim):
    rng = np.random.default_rng(7)
    n = len(sim)
    x = rng.normal(size=(n, 3))
    v = rng.normal(size=(n, 3)).astype(np.float32)  # converted to float64 on the way in
    ages = rng.uniform(0, 5, size=n).astype(np.float32)
    sim.positions, sim.velocities, sim.ages = x, v, ages
    np.testing.assert_array_equal(sim.positions, x)
    np.testing.assert_array_equal(sim.velocities, v.astype(np.float64))
    np.testing.assert_array_equal(sim.ages, ages)
    assert not np.shares_memory(sim.positions, x)


def test_wrong_shapes_are_errors_with_a_message(sim):
    with pytest.raises(molten.Error, match=r"Simulation.positions: expected shape \(\d+, 3\)"):
        sim.positions = np.zeros((len(sim) + 1, 3))
    with pytest.raises(molten.Error, match="Simulation.ages"):
        sim.ages = np.zeros((len(sim), 2), dtype=np.float32)


def test_the_shape_an_array_has_is_named(sim):
    with pytest.raises(molten.Error, match=r"expected shape \(\d+, 3\), got \(3, 3\)"):
        sim.positions = np.zeros((3, 3))
    with pytest.raises(molten.Error, match=r"expected shape \(\d+,\), got \(\d+, 2\)"):
        sim.ages = np.zeros((len(sim), 2), dtype=np.float32)


def test_non_finite_values_are_refused_and_the_state_kept(sim):
    before = sim.positions.copy()
    x = before.copy()
    x[2, 1] = np.nan
    with pytest.raises(molten.Error, match=r"Simulation.positions: row 2 is not finite \(nan\)"):
        sim.positions = x
    np.testing.assert_array_equal(sim.positions, before)
    ages = np.full(len(sim), np.inf, dtype=np.float32)
    with pytest.raises(molten.Error, match=r"Simulation.ages: row 0 is not finite \(inf\)"):
        sim.ages = ages
    masses = sim.masses.copy()
    masses[3] = 0.0
    with pytest.raises(molten.Error, match=r"Simulation.masses: row 3 is not > 0 \(0\)"):
        sim.masses = masses
    with pytest.raises(molten.Error, match=r"the default of 'heat' is not finite"):
        sim.add_attribute("heat", float("nan"))
    assert "heat" not in sim.attribute_names


def test_ids_are_read_only_and_unique(sim):
    ids = sim.ids
    assert ids.dtype == np.uint32 and len(np.unique(ids)) == len(sim)
    with pytest.raises(ValueError):
        ids[0] = 1


def test_attributes_round_trip(sim):
    temp = sim.add_attribute("temperature", 1400.0)
    assert temp.dtype == np.float32 and np.all(temp == np.float32(1400.0))
    temp[:] = np.linspace(1000, 1500, len(sim), dtype=np.float32)
    np.testing.assert_array_equal(sim.attribute("temperature"), temp)
    assert "temperature" in sim.attribute_names
    with pytest.raises(KeyError, match="no particle attribute 'nope'"):
        sim.attribute("nope")


def test_view_keeps_the_simulation_alive(scenes_dir):
    scene = molten.load_scene(os.path.join(scenes_dir, "lava_blob_incline.json"))
    s = molten.Simulation(scene)
    s.advance_frame()
    x = s.positions
    expected = np.array(x)
    del s
    gc.collect()
    np.testing.assert_array_equal(x, expected)  # the view's base still owns the simulation


def test_cache_frame_round_trip(sim, tmp_path):
    temp = sim.add_attribute("temperature", 0.0)
    temp[:] = np.arange(len(sim), dtype=np.float32)
    path = str(tmp_path / "frame_0001.ply")
    sim.write_frame(path)
    frame = molten.read_frame(path)
    assert set(["x", "y", "z", "vx", "vy", "vz", "age", "id", "temperature"]) <= set(frame)
    xyz = np.stack([frame["x"], frame["y"], frame["z"]], axis=1)
    np.testing.assert_array_equal(xyz, sim.positions.astype(np.float32))  # the cache stores float32
    np.testing.assert_array_equal(frame["id"], sim.ids)
    np.testing.assert_array_equal(frame["temperature"], temp)
    with pytest.raises(molten.Error, match="nothing_here.ply"):
        molten.read_frame(str(tmp_path / "nothing_here.ply"))
