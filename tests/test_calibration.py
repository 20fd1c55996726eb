"""Bayesian calibration of the plantar shape (footsee.calibration): statistics, forward model, posterior, MCMC."""

from __future__ import annotations

import json

import numpy as np
import pytest

from footsee import calibration as cal
from footsee.calibration.forward import _build_forward_model
from footsee.calibration import (
    DEFAULT_THETA,
    PARAMETERS,
    STAT_NAMES,
    ObservedStatistics,
    StanceProfile,
    footprint_statistics,
    forward_model,
    load_stats,
    log_posterior,
    log_posterior_batch,
    log_prior,
    plantar_regions_for,
    run_mcmc,
    simulate_statistics,
)
from footsee.errors import FormatError, ValidationError
from footsee.synth.pad_model import DEFAULT_PLANTAR_REGIONS

LOW = np.array([p.low for p in PARAMETERS])
HIGH = np.array([p.high for p in PARAMETERS])
WIDTH = HIGH - LOW


@pytest.fixture(scope="module")
def fast_model():
    """The forward model with 8 instants per stance (cheaper; the same stages)."""
    return forward_model(StanceProfile(n_instants=8))


# ---------------------------------------------------------------------------
# Statistics on hand-made footprints
# ---------------------------------------------------------------------------

def _block_foot(heel=2.0, arch=0.3, meta=1.0, toes=0.5, rows=40, cols=10):
    """A rectangular footprint, toes in row 0: bands by row, each with a constant pressure.

    Row i (0 = front) has xi = (rows - i - 0.5) / rows from the heel.
    """
    img = np.zeros((rows + 4, cols + 4))
    xi = (rows - np.arange(rows) - 0.5) / rows
    val = np.select([xi < 0.30, (xi >= 0.35) & (xi < 0.55), (xi >= 0.60) & (xi < 0.825), xi >= 0.825],
                    [heel, arch, meta, toes], default=0.8 * meta)
    img[2:2 + rows, 2:2 + cols] = val[:, None]
    return img


def test_statistics_of_a_block_foot_are_hand_computable():
    img = _block_foot(heel=2.0, arch=0.3, meta=1.0, toes=0.5)
    d = footprint_statistics(img, 0.005)
    assert d["heel_meta"] == pytest.approx(2.0)
    assert d["midfoot_heel"] == pytest.approx(0.15)
    assert d["toes_meta"] == pytest.approx(0.5)
    assert d["area_ratio"] == pytest.approx(1.0)  # a full rectangle fills its length x width
    assert d["length"] == pytest.approx(40 * 0.005)
    assert d["width"] == pytest.approx(10 * 0.005)
    # middle third of the toeless part (xi < 0.825): rows with xi in [0.275, 0.55) out of xi < 0.825
    xi = (40 - np.arange(40) - 0.5) / 40
    toeless = xi < 0.825
    middle = (xi >= 0.825 / 3) & (xi < 2 * 0.825 / 3)
    assert d["arch_index"] == pytest.approx(middle.sum() / toeless.sum())


def test_statistics_are_unit_free_and_mirror_invariant():
    rng = np.random.default_rng(3)
    img = _block_foot() * (1.0 + 0.2 * rng.random((44, 14)))
    a = footprint_statistics(img, (0.005, 0.005))
    b = footprint_statistics(img * 37.5, (0.005, 0.005))  # another pressure unit
    c = footprint_statistics(img[:, ::-1], (0.005, 0.005))  # the other foot
    d = footprint_statistics(img, (0.008, 0.008))  # another (square) pitch
    for k in STAT_NAMES:
        assert b[k] == pytest.approx(a[k])
        assert c[k] == pytest.approx(a[k])
        assert d[k] == pytest.approx(a[k])


def test_an_ellipse_fills_a_quarter_pi_of_its_box():
    rr, cc = np.mgrid[0:241, 0:101]
    img = (((rr - 120) / 120.5) ** 2 + ((cc - 50) / 50.5) ** 2 <= 1.0).astype(float)
    d = footprint_statistics(img, 0.001)
    assert d["area_ratio"] == pytest.approx(np.pi / 4, abs=0.01)


def test_statistics_reject_empty_images():
    with pytest.raises(ValidationError, match="no load"):
        footprint_statistics(np.zeros((20, 10)), 0.005)
    tiny = np.zeros((20, 10))
    tiny[5, 5] = 1.0
    with pytest.raises(ValidationError, match="too small"):
        footprint_statistics(tiny, 0.005)


# ---------------------------------------------------------------------------
# Parameters and the forward model
# ---------------------------------------------------------------------------

def test_defaults_map_to_the_simulators_plantar_shape():
    assert plantar_regions_for(DEFAULT_THETA) == DEFAULT_PLANTAR_REGIONS
    for p, d in zip(PARAMETERS, DEFAULT_THETA):
        assert p.low < d < p.high
    th = DEFAULT_THETA.copy()
    th[0] = 1.2  # heel_scale: only the heel's semi-axes change
    regs = plantar_regions_for(th)
    for r, r0 in zip(regs, DEFAULT_PLANTAR_REGIONS):
        if r0.name == "heel":
            assert r.half_length == pytest.approx(1.2 * r0.half_length)
            assert r.half_width == pytest.approx(1.2 * r0.half_width)
            assert r.amplitude == r0.amplitude
        else:
            assert r == r0
    with pytest.raises(ValidationError):
        plantar_regions_for(DEFAULT_THETA[:3])


def test_forward_model_is_deterministic(fast_model):
    th = np.array([0.9, 1.1, 0.3, 0.2])
    a = simulate_statistics(th, fast_model)
    b = simulate_statistics(th, fast_model)
    rebuilt = _build_forward_model(StanceProfile(n_instants=8), fast_model.params, 1.75, 0.00508)
    c = simulate_statistics(th, rebuilt)
    assert np.all(np.isfinite(a))
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    # batching does not change a θ's statistics
    batch = fast_model.statistics(np.stack([DEFAULT_THETA, th, HIGH]))
    np.testing.assert_allclose(batch[1], a, rtol=1e-12)


def test_forward_model_plate_puts_one_sample_per_sensel(fast_model):
    # mid-stance (foot flat): every contacting sole sample in its own sensel, on the plate
    m = fast_model
    i = m.n_instants // 2
    r, c = m.spec.world_to_cell(m.xz[i, :, 0], m.xz[i, :, 1])
    assert np.allclose(r, np.round(r), atol=0.1)
    cells = np.round(r).astype(int) * 1000 + np.round(c).astype(int)
    assert np.unique(cells).size == cells.size
    assert r.min() >= 0 and r.max() < m.spec.rows and c.min() >= 0 and c.max() < m.spec.cols


def test_forward_model_conserves_the_force(fast_model):
    frames = fast_model.frames(DEFAULT_THETA[None])[0]
    total = frames.sum(axis=(1, 2)) * fast_model.spec.sensel_area
    np.testing.assert_allclose(total, fast_model.force, rtol=1e-9)


def test_larger_heel_lowers_its_peak_and_heel_amplitude_hardly_matters():
    rows, table = cal.sensitivity()
    j = STAT_NAMES.index("heel_meta")
    heel_scale = table[rows.index("heel_scale"), j]
    heel_amp = table[rows.index("heel amplitude (fixed)"), j]
    assert heel_scale < 0  # the same load on a larger heel: lower peak pressure
    assert abs(heel_amp) < 0.2 * abs(heel_scale)


# ---------------------------------------------------------------------------
# Prior, likelihood, posterior
# ---------------------------------------------------------------------------

def _stats_for(theta, model, sigma, seed):
    y = simulate_statistics(theta, model) + sigma * np.random.default_rng(seed).standard_normal(len(STAT_NAMES))
    return ObservedStatistics(y, sigma)


def test_log_posterior_is_minus_inf_outside_the_prior(fast_model):
    stats = _stats_for(DEFAULT_THETA, fast_model, np.full(len(STAT_NAMES), 0.05), 0)
    assert np.isfinite(log_posterior(DEFAULT_THETA, stats, fast_model))
    assert log_prior(DEFAULT_THETA) == pytest.approx(-np.sum(np.log(WIDTH)))
    for j in range(len(PARAMETERS)):
        for v in (LOW[j] - 1e-6, HIGH[j] + 1e-6, np.nan):
            th = DEFAULT_THETA.copy()
            th[j] = v
            assert log_prior(th) == -np.inf
            assert log_posterior(th, stats, fast_model) == -np.inf
            assert log_posterior_batch(th[None], stats, fast_model)[0] == -np.inf


def test_log_posterior_is_prior_plus_gaussian(fast_model):
    sigma = np.array([0.1, 0.05, 0.02, 0.03])
    stats = _stats_for(DEFAULT_THETA, fast_model, sigma, 1)
    th = np.array([1.1, 0.9, 0.3, 0.25])
    S = simulate_statistics(th, fast_model)
    expected = (-np.sum(np.log(WIDTH)) - 0.5 * np.sum(((S - stats.values) / sigma) ** 2)
                - np.sum(np.log(sigma)) - 0.5 * len(S) * np.log(2 * np.pi))
    assert log_posterior(th, stats, fast_model) == pytest.approx(expected)
    batch = log_posterior_batch(np.stack([th, DEFAULT_THETA]), stats, fast_model)
    assert batch[0] == pytest.approx(expected)
    assert batch[1] == pytest.approx(log_posterior(DEFAULT_THETA, stats, fast_model))


def test_observed_statistics_validate():
    with pytest.raises(ValidationError):
        ObservedStatistics(np.ones(3), np.ones(3))
    with pytest.raises(ValidationError):
        ObservedStatistics(np.ones(4), np.array([0.1, 0.1, 0.0, 0.1]))


def test_load_stats_reads_the_target_and_rejects_bad_files(tmp_path):
    doc = {"target": {"source": "test", "values": {k: 0.1 * (i + 1) for i, k in enumerate(STAT_NAMES)},
                      "sigma": {k: 0.01 for k in STAT_NAMES}}}
    p = tmp_path / "stats.json"
    p.write_text(json.dumps(doc))
    s = load_stats(p)
    np.testing.assert_allclose(s.values, [0.1, 0.2, 0.3, 0.4])
    np.testing.assert_allclose(s.sigma, 0.01)
    del doc["target"]["sigma"][STAT_NAMES[2]]
    p.write_text(json.dumps(doc))
    with pytest.raises(FormatError, match=STAT_NAMES[2]):
        load_stats(p)
    p.write_text("{not json")
    with pytest.raises(FormatError, match="JSON"):
        load_stats(p)


def test_committed_statistics_load():
    s = load_stats()  # figures/calibration_stats.json, as the notebook reads it
    assert s.values.shape == (len(STAT_NAMES),)
    assert np.all(s.sigma > 0)


def test_committed_statistics_match_mun104(mun104_dir):
    from footsee.io.plantar import read_mun104
    f = read_mun104(mun104_dir / "MUN104L.csv")
    d = footprint_statistics(f.values[0], (f.row_pitch, f.col_pitch))
    s = load_stats()
    np.testing.assert_allclose(s.values, [d[k] for k in STAT_NAMES], atol=1e-4)


# ---------------------------------------------------------------------------
# MCMC: recovery of known parameters
# ---------------------------------------------------------------------------

#: Observation errors of the recovery test (a fifth to a quarter of the real data's between-subject spread).
RECOVERY_SIGMA = np.array([0.08, 0.03, 0.015, 0.015])
#: The posterior median must lie within this fraction of each prior box of the truth. The midfoot
#: parameters stay weakly determined even at these errors (their 95 % intervals span about half the
#: box), hence the generous tolerance; heel_scale is checked to be constrained in addition.
MEDIAN_TOLERANCE = 0.4


@pytest.mark.parametrize("theta_true, seed", [
    (np.array([0.80, 1.15, 0.40, 0.15]), 11),
    (np.array([1.20, 0.85, 0.35, 0.30]), 12),
])
def test_mcmc_recovers_known_parameters(fast_model, theta_true, seed):
    """Data simulated at θ_true with noise of RECOVERY_SIGMA: θ_true in every 95 % interval.

    Statistical test with fixed seeds: the walkers start anywhere in the prior
    box; after 16 x 240 steps (a third burnt) each parameter's central 95 %
    interval must hold its true value, the median must lie within
    MEDIAN_TOLERANCE of the prior width of it, and the best-determined
    parameter (heel_scale) must be constrained well inside its prior.
    """
    stats = _stats_for(theta_true, fast_model, RECOVERY_SIGMA, seed)
    res = run_mcmc(stats, nwalkers=16, nsteps=240, seed=seed, model=fast_model)
    lo, hi = res.interval(0.95)
    assert np.all((lo <= theta_true) & (theta_true <= hi)), (lo, theta_true, hi)
    assert np.all(np.abs(res.median - theta_true) <= MEDIAN_TOLERANCE * WIDTH), (res.median, theta_true)
    assert hi[0] - lo[0] < 0.5 * WIDTH[0]
    assert 0.15 < res.acceptance_fraction.mean() < 0.8


def test_run_mcmc_is_reproducible_and_reports_diagnostics(fast_model):
    stats = _stats_for(DEFAULT_THETA, fast_model, RECOVERY_SIGMA * 3, 5)
    a = run_mcmc(stats, nwalkers=8, nsteps=12, seed=3, model=fast_model)
    b = run_mcmc(stats, nwalkers=8, nsteps=12, seed=3, model=fast_model)
    np.testing.assert_array_equal(a.chain, b.chain)
    assert a.chain.shape == (12, 8, len(PARAMETERS))
    assert a.log_prob.shape == (12, 8)
    assert a.burn == 4 and a.samples.shape == (8 * 8, len(PARAMETERS))
    assert a.autocorr_time.shape == (len(PARAMETERS),) and np.all(a.autocorr_time > 0)
    assert not a.autocorr_reliable  # 8 post-burn steps are far fewer than 50 τ
    assert np.all((a.acceptance_fraction >= 0) & (a.acceptance_fraction <= 1))
    assert np.all(np.isfinite(a.log_prob))
    lo, hi = a.interval(0.68)
    assert np.all(lo <= a.median) and np.all(a.median <= hi)
    rows = a.summary()
    assert [r["parameter"] for r in rows] == list(cal.PARAMETER_NAMES)
    with pytest.raises(ValidationError):
        run_mcmc(stats, nwalkers=4, nsteps=10, model=fast_model)


def test_corner_plot_draws_the_lower_triangle():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rng = np.random.default_rng(0)
    x = rng.normal(size=(3000, 3)) * [1.0, 2.0, 0.5] + [0.0, 1.0, -1.0]
    fig = cal.corner_plot(x, ("a", "b", "c"), truths=np.array([0.0, 1.0, -1.0]))
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == 6  # 3 histograms + 3 pairs
    titles = [ax.get_title() for ax in visible if ax.get_title()]
    assert len(titles) == 3 and titles[1].startswith("b\n")
    assert float(titles[1].split("\n")[1].split()[0]) == pytest.approx(1.0, abs=0.1)  # the median of b
    plt.close(fig)
