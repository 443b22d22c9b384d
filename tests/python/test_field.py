"""The seed field evaluated from Python equals the C++ values: bit for bit against the C ABI
(include/molten/field.h, through the field_reference helper) and against a hand-computed case."""
import subprocess

import molten
import numpy as np
import pytest


def random_particles(n, seed):
    """A jittered 0.04 m lattice (pairs within h = 0.1 m), random velocities and ages up to 150 frames."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(n ** (1 / 3)))
    grid = np.stack(np.meshgrid(*[np.arange(side)] * 3, indexing="ij"), -1).reshape(-1, 3)[:n]
    x = grid * 0.04 + rng.uniform(-0.01, 0.01, size=(n, 3))
    v = rng.normal(scale=0.5, size=(n, 3))
    m = rng.uniform(0.5, 2.0, size=n)
    ages = rng.uniform(0.0, 150 / 24, size=n)
    return x, v, m, ages


def reference_forces(helper, tmp_path, x, v, m, ages, dt, frame, mode):
    src, dst = tmp_path / "in.bin", tmp_path / "out.bin"
    with open(src, "wb") as f:
        np.array([len(m)], "<i8").tofile(f)
        np.array([dt], "<f8").tofile(f)
        np.array([frame], "<i8").tofile(f)
        for a in (x, v, m, ages):
            np.ascontiguousarray(a, "<f8").tofile(f)
    run = subprocess.run([helper, str(src), str(dst), mode], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    return np.fromfile(dst, "<f8").reshape(-1, 3)


@pytest.mark.parametrize("mode,n", [("corrected", 1000), ("literal", 300)])
def test_field_matches_the_c_abi_exactly(field_reference, tmp_path, mode, n):
    x, v, m, ages = random_particles(n, seed=3)
    forces = molten.SeedField(mode=mode).evaluate(x, v, m, ages, 1 / 96, 40)
    expected = reference_forces(field_reference, tmp_path, x, v, m, ages, 1 / 96, 40, mode)
    assert forces.shape == (n, 3)
    assert np.abs(expected).max() > 1e-3  # the case exercises real forces, not only zeros
    np.testing.assert_array_equal(forces, expected)  # same inputs, same code: identical doubles


def test_field_by_hand_two_separating_old_particles():
    # Corrected reading, defaults (r = 0.05 so h = 0.1, R = 0.125; k_c = 0.5; c = 2; MAXFRAMES = 120;
    # gravity_scale 0.1). The pair separates (no viscosity impulse); both are 90 frames old (> 50:
    # cohesion on; age fraction a = 0.75). F_i = m_i k_c (x_j - x_i) - c a m_i v_i + 0.1 m_i g.
    x = np.array([[0.0, 0.0, 0.0], [0.09, 0.0, 0.0]])
    v = np.array([[-0.1, 0.0, 0.0], [0.1, 0.0, 0.0]])
    m = np.array([2.0, 3.0])
    ages = np.full(2, 90 / 24)
    forces = molten.SeedField().evaluate(x, v, m, ages, 1 / 96, 100)
    g = np.array([0.0, 0.0, -9.81])
    expected = np.array([m[i] * 0.5 * (x[1 - i] - x[i]) - 2.0 * 0.75 * m[i] * v[i] + 0.1 * m[i] * g for i in range(2)])
    np.testing.assert_allclose(forces, expected, rtol=1e-12, atol=1e-14)


def test_field_accepts_float32_and_host_gravity():
    x, v, m, ages = random_particles(64, seed=5)
    f64 = molten.SeedField(gravity=(0, -9.81, 0)).evaluate(x, v, m, ages, 0.01, 3)
    f32 = molten.SeedField(gravity=(0, -9.81, 0)).evaluate(*(a.astype(np.float32) for a in (x, v, m, ages)), 0.01, 3)
    assert f32.dtype == np.float64
    np.testing.assert_allclose(f32, f64, rtol=1e-4, atol=1e-4)  # float32 inputs: ~1e-7 relative rounding


@pytest.mark.parametrize("kwargs,message", [
    (dict(radius=0.0), "seed field: radius must be finite and > 0"),
    (dict(viscosity=-1.0), "seed field: viscosity must be finite and >= 0"),
    (dict(mode="maya"), 'mode must be one of "literal", "corrected", got "maya"'),
    (dict(radiuss=0.1), "unknown parameter 'radiuss'"),
])
def test_bad_parameters_raise(kwargs, message):
    with pytest.raises(molten.Error, match=message):
        molten.SeedField(**kwargs)


def test_bad_arrays_raise():
    x, v, m, ages = random_particles(8, seed=1)
    field = molten.SeedField()
    bad = m.copy()
    bad[3] = 0.0
    with pytest.raises(molten.Error, match=r"masses\[3\] = 0 must be finite and > 0"):
        field.evaluate(x, v, bad, ages, 0.01, 0)
    with pytest.raises(molten.Error, match=r"velocities must have shape \(8, 3\)"):
        field.evaluate(x, v[:4], m, ages, 0.01, 0)
    with pytest.raises(molten.Error, match="dt must be finite and > 0"):
        field.evaluate(x, v, m, ages, 0.0, 0)
