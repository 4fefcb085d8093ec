# Copyright 2026 AUV formation team
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Table 4.1 of the thesis: five Q/R weightings, one vehicle, straight target (section 4.7).

Set-up (config/table4_1.yaml, :mod:`auv_lq_controller.table41`): the vehicle starts on its
first reference point (no position or heading error, as the thesis keeps them "to a
minimum") at 0.1 m/s; target on heading 0 at 1.5 m/s; L = 15 m; dt = 0.1 s; 200 s.  Both
result columns by the thesis's definitions: X = x - x_ref, Range = LOS distance - L, as
means over the last 20 %.

Seed law (fixed gain at the first step): X = -1.62 Vt^2 / (K[0,3] + 5) exactly, i.e.
-0.6075, -0.6075, -0.3645, -0.3020, -0.2430 m, and Range = |X|.  The thesis's Range exceeds
its |X| by one step of target motion (0.15 m), which a range measured to the target one step
later reproduces; its X is 0.07-0.11 m smaller than ours and is not a steady state of the
printed law (tested below): that residual is not explained.
"""

import math

from auv_dynamics_sim.model import load_params
from auv_lq_controller.table41 import load_table41, run_trial
from numpy.testing import assert_allclose
import pytest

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
    return load_table41()


@pytest.fixture(scope='module')
def params():
    return load_params(profile='seed', fins='code')


@pytest.fixture(scope='module')
def seed_results(scenario, params):
    return {t[0]: run_trial(scenario, t[0], params) for t in TRIALS}


@pytest.fixture(scope='module')
def improved_results(scenario, params):
    return {t[0]: run_trial(scenario, t[0], params, law='improved', gain_policy='scheduled')
            for t in TRIALS}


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


def test_initial_error_is_kept_to_a_minimum(scenario, seed_results):
    """The vehicle starts on its reference point; only trials 3-5 start at full thrust."""
    assert scenario['target']['x0'] == scenario['L'] and scenario['target']['y0'] == 0.0
    assert scenario['vehicle']['x0'][3:] == [0.0, 0.0, 0.0]
    full = [t for t, r in seed_results.items() if r.saturated_steps > 0]
    assert full == [3, 4, 5], {t: r.first_thrust for t, r in seed_results.items()}
    assert seed_results[1].first_thrust < 19.0 and seed_results[2].first_thrust < 19.0


def test_readme_table_is_the_printed_table(seed_results):
    """The README's Table 4.1 is what ``python -m auv_lq_controller.table41`` prints."""
    from pathlib import Path

    from auv_lq_controller.table41 import table_lines
    readme = Path(__file__).resolve().parents[3] / 'README.md'
    text = readme.read_text(encoding='utf-8').splitlines()
    lines = table_lines(list(seed_results.values()))
    start = text.index(lines[0])
    assert text[start:start + len(lines)] == lines


@pytest.mark.parametrize('trial', [t[0] for t in TRIALS])
def test_seed_law_steady_state_is_the_thrust_balance(seed_results, trial):
    r = seed_results[trial]
    theory = 1.62 * 1.5 ** 2 / (r.K[0, 3] + 5.0)
    assert_allclose(r.K[0, 3], math.sqrt(TRIALS[trial - 1][1][3] / TRIALS[trial - 1][2][0]),
                    rtol=1e-6)                                  # |K(1,4:5)| = sqrt(qx/r1)
    assert_allclose(r.X, -theory, atol=2e-4)                    # behind the reference
    assert_allclose(r.range, theory, atol=2e-4)                 # on the track: Range = |X|
    assert abs(r.Y) < 1e-4 and abs(r.heading) < 1e-4
    assert_allclose(r.final_state[0], 1.5, atol=1e-3)           # keeps the target's speed


@pytest.mark.parametrize('trial', [t[0] for t in TRIALS])
def test_thesis_range_is_range_to_the_target_one_step_ahead(seed_results, trial):
    """Our range to the target one step later exceeds our |X| by the thesis's 0.15 m."""
    r = seed_results[trial]
    _, _, _, x_thesis, _, range_thesis = TRIALS[trial - 1]
    assert_allclose(r.range_ahead - abs(r.X), range_thesis - abs(x_thesis), atol=5e-4)


@pytest.mark.parametrize('trial', [t[0] for t in TRIALS])
def test_thesis_x_is_not_a_steady_state_of_the_printed_law(seed_results, trial):
    """
    Show that the printed law cannot hold the thesis's X: its thrust falls short there.

    (K[0,3] + 5) |X_thesis| falls 0.66-1.07 N short of the 3.645 N that holds 1.5 m/s,
    so the residual X difference (0.07-0.11 m) is not explained by the printed law.
    """
    r = seed_results[trial]
    x_thesis = TRIALS[trial - 1][3]
    thrust = (r.K[0, 3] + 5.0) * abs(x_thesis)
    assert 0.6 < 1.62 * 1.5 ** 2 - thrust < 1.1
    assert 0.06 < abs(r.X) - abs(x_thesis) < 0.12


@pytest.mark.parametrize('trial, theory', [(1, 0.6075), (2, 0.6075), (3, 0.3645),
                                           (4, 0.3020), (5, 0.2430)])
def test_seed_steady_error_values(seed_results, trial, theory):
    assert_allclose(seed_results[trial].range, theory, atol=5e-4)


def test_improved_law_removes_the_range_error_trial_5(improved_results):
    r = improved_results[5]
    assert abs(r.X) < 0.01 and abs(r.range) < 0.01
    assert_allclose(r.final_state[0], 1.5, atol=1e-3)


@pytest.mark.parametrize('trial', [t[0] for t in TRIALS])
def test_improved_law_all_trials(improved_results, seed_results, trial):
    assert abs(improved_results[trial].range) < 0.01 < seed_results[trial].range


@pytest.mark.parametrize('ki, bound', [(0.0, None), (0.5, 0.01)])
def test_integral_action_removes_a_drag_model_error(scenario, params, ki, bound):
    """
    Check that the integral action removes the X error of a drag model error.

    Plant drag X_uu = -2.0 kg/m, controller assumes -1.62: feed-forward is short by
    0.38 * 1.5^2 = 0.855 N; without the integral e = 0.855 / (K14 + along_gain) = 0.057 m.
    """
    import dataclasses
    plant = dataclasses.replace(params, X_uu=-2.0)
    r = run_trial(scenario, 5, params, law='improved', gain_policy='scheduled', ki=ki,
                  plant=plant)
    if bound is None:
        assert_allclose(abs(r.X), 0.38 * 1.5 ** 2 / (r.K[0, 3] + 5.0), rtol=0.02)
    else:
        assert abs(r.X) < bound
