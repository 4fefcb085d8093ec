"""Table 4.1 of the thesis: five Q/R weightings, one vehicle, straight target (section 4.7).

Scenario (config/table4_1.yaml): target at (20, 0) m, heading 0, 1.5 m/s; vehicle at the
origin, heading 0, u = 0.1 m/s (5 m behind its first reference); L = 15 m; dt = 0.1 s;
200 s.  Reference each step (eqs 8.1-8.3): the point L behind the target on the line of
sight from the vehicle, psi_ref = LOS angle, u_ref = target speed, v_ref = r_ref = 0.
Steady-state range error: mean of sqrt(ex^2 + ey^2) to the reference over the last 20 %.

Seed law (fixed gain at the first step): the error is the thrust balance
1.62 u^2 = (K[0,3] + 5) e, i.e. 0.6075, 0.6075, 0.3645, 0.3020, 0.2430 m; the thesis
prints 0.6471, 0.6449, 0.4463, 0.3846, 0.3218 m.  Each of its Range values exceeds its
|X| column by 0.1498-0.1500 m = 1.5 m/s * 0.1 s, i.e. the thesis measured the range one
step out of phase with the reference; we match within 0.1 m.
"""

import math

import numpy as np
from numpy.testing import assert_allclose
import pytest
import yaml

from auv_dynamics_sim.model import load_params, rk4_step
from auv_dynamics_sim.util import find_config
from auv_lq_controller.lq import ControllerConfig, LQTracker

# Literal transcription of Table 4.1 (Q and R diagonals; the thesis's result columns).
TRIALS = (
    # trial, Q diagonal,                       R diagonal, X (m),   Y (m),     Range (m)
    (1, (1.0, 1.0, 1.0, 1.0, 1.0, 1.0), (1.0, 1.0), -0.4973, -0.6533e-3, 0.6471),
    (2, (10.0, 0.0, 10.0, 1.0, 1.0, 10.0), (1.0, 1.0), -0.4951, 0.0026e-3, 0.6449),
    (3, (0.0, 0.0, 0.0, 25.0, 25.0, 100.0), (1.0, 10.0), -0.2963, 0.0032e-3, 0.4463),
    (4, (0.0, 0.0, 0.0, 500.0, 500.0, 1000.0), (10.0, 500.0), -0.2346, 0.0310e-3, 0.3846),
    (5, (0.0, 0.0, 0.0, 500.0, 500.0, 1500.0), (5.0, 500.0), -0.1718, -0.7194e-3, 0.3218),
)


@pytest.fixture(scope='module')
def scenario():
    with open(find_config('table4_1.yaml'), encoding='utf-8') as fh:
        return yaml.safe_load(fh)


@pytest.fixture(scope='module')
def params():
    return load_params(profile='seed', fins='code')


def run_trial(scenario, params, cfg, plant=None):
    """Single-vehicle LOS tracking run; returns (steady range error m, tracker, final x)."""
    plant = params if plant is None else plant
    dt = scenario['time']['dt']
    n = int(round(scenario['time']['duration'] / dt))
    L = scenario['L']
    tgt = scenario['target']
    xt, yt = tgt['x0'], tgt['y0']
    heading = math.radians(tgt['heading_deg'])
    speed = tgt['speed']
    x = np.array(scenario['vehicle']['x0'], dtype=float)
    tracker = LQTracker(cfg, params)
    ranges = np.empty(n)
    for k in range(n):
        los = math.atan2(yt - x[4], xt - x[3])
        x_ref = np.array([speed, 0.0, 0.0, xt - L * math.cos(los), yt - L * math.sin(los),
                          los])
        tau = tracker.step(k * dt, x, x_ref)
        ranges[k] = math.hypot(x_ref[3] - x[3], x_ref[4] - x[4])
        x = rk4_step(x, tau, dt, plant, scenario['time']['substeps'])
        xt += speed * dt * math.cos(heading)
        yt += speed * dt * math.sin(heading)
    tail = int(round(scenario['steady_fraction'] * n))
    return float(np.mean(ranges[-tail:])), tracker, x


@pytest.fixture(scope='module')
def seed_results(scenario, params):
    out = {}
    for trial, q, r, *_ in TRIALS:
        cfg = ControllerConfig.from_diag(q, r, law='seed', gain_policy='fixed')
        out[trial] = run_trial(scenario, params, cfg)
    return out


@pytest.fixture(scope='module')
def improved_results(scenario, params):
    out = {}
    for trial, q, r, *_ in TRIALS:
        cfg = ControllerConfig.from_diag(q, r, law='improved', gain_policy='scheduled')
        out[trial] = run_trial(scenario, params, cfg)
    return out


def test_yaml_matches_the_thesis_transcription(scenario):
    assert [t['trial'] for t in scenario['trials']] == [t[0] for t in TRIALS]
    for entry, (trial, q, r, x_err, y_err, rng) in zip(scenario['trials'], TRIALS):
        assert_allclose(entry['Q_diag'], q, rtol=0, atol=0)
        assert_allclose(entry['R_diag'], r, rtol=0, atol=0)
        assert_allclose([entry['thesis'][k] for k in ('X', 'Y', 'range')],
                        [x_err, y_err, rng], rtol=0, atol=0)
    assert scenario['L'] == 15.0 and scenario['target']['speed'] == 1.5
    assert scenario['time']['dt'] == 0.1


def test_thesis_range_exceeds_x_by_one_step_of_target_motion():
    """Range - |X| = 0.15 m = 1.5 m/s * 0.1 s for every trial (how dt and speed are inferred)."""
    for _, _, _, x_err, _, rng in TRIALS:
        assert_allclose(rng - abs(x_err), 0.15, atol=3e-4)


def test_print_table(seed_results, improved_results):
    lines = ['', 'Table 4.1 steady-state range error (m), last 20 % of 200 s',
             'trial   thesis    seed law   theory 1.62*1.5^2/(K14+5)   improved (scheduled)']
    for trial, *_, rng in TRIALS:
        e, tracker, _ = seed_results[trial]
        theory = 1.62 * 1.5 ** 2 / (tracker.K[0, 3] + 5.0)
        lines.append(f'{trial:5d}   {rng:.4f}    {e:.4f}     {theory:.4f}'
                     f'                      {improved_results[trial][0]:.2e}')
    print('\n'.join(lines))


@pytest.mark.parametrize('trial', [t[0] for t in TRIALS])
def test_seed_law_reproduces_table_4_1(seed_results, trial):
    _, _, _, _, _, thesis_range = TRIALS[trial - 1]
    e, tracker, x = seed_results[trial]
    assert tracker.n_relin == 1                                 # gain of the first step
    assert abs(e - thesis_range) < 0.1
    theory = 1.62 * 1.5 ** 2 / (tracker.K[0, 3] + 5.0)
    assert_allclose(e, theory, atol=1e-3)                       # the structural error
    assert_allclose(x[0], 1.5, atol=1e-3)                       # keeps the target's speed
    assert abs(x[4]) < 1e-3 and abs(x[5]) < 1e-3               # on the line, heading 0


@pytest.mark.parametrize('trial, theory', [(1, 0.6075), (2, 0.6075), (3, 0.3645),
                                           (4, 0.3020), (5, 0.2430)])
def test_seed_steady_error_values(seed_results, trial, theory):
    assert_allclose(seed_results[trial][0], theory, atol=5e-4)


def test_improved_law_removes_the_range_error_trial_5(improved_results):
    e, tracker, x = improved_results[5]
    assert e < 0.01
    assert tracker.n_relin >= 1
    assert_allclose(x[0], 1.5, atol=1e-3)


@pytest.mark.parametrize('trial', [t[0] for t in TRIALS])
def test_improved_law_all_trials(improved_results, seed_results, trial):
    assert improved_results[trial][0] < 0.01 < seed_results[trial][0]


@pytest.mark.parametrize('ki, bound', [(0.0, None), (0.5, 0.01)])
def test_integral_action_removes_a_drag_model_error(scenario, params, ki, bound):
    """Plant drag X_uu = -2.0 kg/m, controller assumes -1.62: feed-forward is short by
    0.38 * 1.5^2 = 0.855 N; without the integral e = 0.855 / (K14 + along_gain) = 0.057 m.
    """
    import dataclasses
    plant = dataclasses.replace(params, X_uu=-2.0)
    q, r = TRIALS[4][1], TRIALS[4][2]
    cfg = ControllerConfig.from_diag(q, r, law='improved', gain_policy='scheduled', ki=ki)
    e, tracker, _ = run_trial(scenario, params, cfg, plant=plant)
    if bound is None:
        assert_allclose(e, 0.38 * 1.5 ** 2 / (tracker.K[0, 3] + cfg.along_gain), rtol=0.02)
    else:
        assert e < bound
