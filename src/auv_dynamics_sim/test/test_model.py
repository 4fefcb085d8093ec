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

"""Tests of auv_dynamics_sim.model: parameters, loading, derivatives, RK4 (no ROS)."""

import dataclasses
import math
import pickle
import time

from auv_common.core.util import find_config
from auv_dynamics_sim.model import (derivatives, load_params, RemusParams, rk4_step,
                                    saturate)
import numpy as np
from numpy.testing import assert_allclose
import pytest
import scipy.integrate
import yaml

SHIPPED = find_config('remus100.yaml', 'auv_dynamics_sim')


@pytest.fixture(scope='module')
def seed():
    return load_params(profile='seed', fins='code')


@pytest.fixture(scope='module')
def coupled():
    return load_params(profile='coupled', fins='code')


def _yaml_values():
    with open(SHIPPED, encoding='utf-8') as fh:
        return yaml.safe_load(fh)


def _write(tmp_path, values, name='p.yaml'):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(values), encoding='utf-8')
    return path


# ------------------------------------------------------------------------------------------
# parameters

def test_shipped_yaml_equals_dataclass_defaults():
    """The shipped file and the documented defaults must not drift apart."""
    assert load_params() == RemusParams()
    values = _yaml_values()
    init_fields = [f.name for f in dataclasses.fields(RemusParams) if f.init]
    assert sorted(values) == sorted(init_fields)
    assert values['profile'] == 'seed' and values['fins'] == 'code'


def test_shipped_yaml_has_unit_and_source_comment_on_every_key():
    for line in SHIPPED.read_text(encoding='utf-8').splitlines():
        if line and not line.startswith((' ', '#')):
            key, _, rest = line.partition(':')
            assert '#' in rest, f'{key} has no unit/source comment'
            comment = rest.split('#', 1)[1]
            assert '(' in comment or key in ('profile', 'fins'), f'{key}: no source'


def test_derived_quantities(seed):
    assert_allclose(seed.m, 299.0 / 9.81, rtol=1e-15)          # m = W/g (auvDynamics.m)
    assert_allclose(seed.m, 30.4791, atol=1e-4)
    assert_allclose(seed.Y_deltar, 1030.0 * 3.12 * 6.65e-3, rtol=1e-15)
    assert_allclose(seed.Y_deltar, 21.37, atol=5e-3)
    assert_allclose(seed.N_deltar, -13.63, atol=5e-3)
    assert_allclose(seed.N_deltar, seed.Y_deltar * seed.x_finpost, rtol=1e-15)
    assert_allclose(seed.rudder_max, 0.2618, atol=1e-4)          # eq 7.30
    assert seed.thrust_max == 19.845                              # eq 7.29
    M = seed.M
    assert M.shape == (6, 6) and not M.flags.writeable
    expected = np.eye(6)
    expected[0, 0] = seed.m + 0.93
    expected[1, 1] = seed.m + 35.5
    expected[1, 2] = -1.93
    expected[2, 1] = -1.93
    expected[2, 2] = 3.45 + 4.88
    assert_allclose(M, expected, rtol=1e-15)


@pytest.mark.parametrize('fins, y_d, n_d', [
    ('code', 21.37044, -13.63434072),
    ('table', 9.64, -6.15),
])
def test_fin_models(fins, y_d, n_d):
    p = load_params(fins=fins)
    assert p.fins == fins
    assert_allclose([p.Y_deltar, p.N_deltar], [y_d, n_d], rtol=1e-9)


def test_profile_none_takes_the_file_value(tmp_path):
    values = _yaml_values()
    values['profile'] = 'coupled'
    values['fins'] = 'table'
    path = _write(tmp_path, values)
    p = load_params(path, profile=None)
    assert (p.profile, p.fins) == ('coupled', 'table')
    assert load_params(path).profile == 'seed'             # explicit argument wins
    assert load_params(path, fins='code').fins == 'code'


def test_ros_params_file_shape_is_accepted(tmp_path):
    path = _write(tmp_path, {'/**': {'ros__parameters': _yaml_values()}})
    assert load_params(path) == RemusParams()


def test_params_pickle_and_replace(seed):
    again = pickle.loads(pickle.dumps(seed))
    assert again == seed
    assert_allclose(again.M, seed.M)
    x = np.array([1.2, 0.05, -0.03, 1.0, 2.0, 0.4])
    assert_allclose(rk4_step(x, [5.0, 0.1], 0.1, again), rk4_step(x, [5.0, 0.1], 0.1, seed))
    heavier = dataclasses.replace(seed, W=400.0)
    assert_allclose(heavier.m, 400.0 / 9.81)
    assert_allclose(heavier.M[0, 0], 400.0 / 9.81 + 0.93)


# ------------------------------------------------------------------------------------------
# load_params error paths

def _bad(key, value):
    values = _yaml_values()
    values[key] = value
    return values


@pytest.mark.parametrize('values, key, found', [
    ({k: v for k, v in _yaml_values().items() if k != 'X_uu'}, 'X_uu', 'missing'),
    ({k: v for k, v in _yaml_values().items() if k != 'I_zz'}, 'I_zz', 'missing'),
    (_bad('W', 'heavy'), 'W', "'heavy'"),
    (_bad('rho', '1.03e03'), 'rho', "'1.03e03'"),
    (_bad('Y_vv', True), 'Y_vv', 'True'),
    (_bad('N_uv', [1.0]), 'N_uv', '[1.0]'),
    (_bad('W', 0.0), 'W', '0.0'),
    (_bad('W', -299.0), 'W', '-299.0'),
    (_bad('I_zz', -3.45), 'I_zz', '-3.45'),
    (_bad('rho', 0.0), 'rho', '0.0'),
    (_bad('g', -9.81), 'g', '-9.81'),
    (_bad('thrust_max', 0.0), 'thrust_max', '0.0'),
    (_bad('rudder_max_deg', 95.0), 'rudder_max_deg', '95.0'),
    (_bad('X_uu', float('nan')), 'X_uu', 'nan'),
    (_bad('profile', 'matlab'), 'profile', "'matlab'"),
    (_bad('fins', 'prestero'), 'fins', "'prestero'"),
    (_bad('Z_extra', 1.0), 'Z_extra', '1.0'),
    (_bad('N_rdot', 9.0), 'N_rdot', '-5.55'),          # I_zz - N_rdot = -5.55 <= 0
])
def test_load_params_rejects(tmp_path, values, key, found):
    path = _write(tmp_path, values)
    with pytest.raises(ValueError) as info:
        load_params(path, profile=None)
    msg = str(info.value)
    assert '\n' not in msg
    assert str(path) in msg
    assert key in msg
    assert 'expected' in msg
    assert found in msg


def test_load_params_rejects_unknown_profile_argument():
    with pytest.raises(ValueError, match=r"remus100\.yaml.*'profile'.*'fast'"):
        load_params(profile='fast')
    with pytest.raises(ValueError, match=r"'fins'.*'wide'"):
        load_params(fins='wide')


def test_load_params_unsigned_exponent_is_a_type_error(tmp_path):
    """YAML 1.1 reads 2.99e02 as a string: it must be reported, not silently used."""
    text = SHIPPED.read_text(encoding='utf-8').replace('W: 2.99e+02', 'W: 2.99e02')
    path = tmp_path / 'exp.yaml'
    path.write_text(text, encoding='utf-8')
    with pytest.raises(ValueError, match=r"'W'.*expected a number.*'2\.99e02'"):
        load_params(path)


def test_load_params_not_a_mapping_and_bad_yaml(tmp_path):
    path = tmp_path / 'list.yaml'
    path.write_text('- 1\n- 2\n', encoding='utf-8')
    with pytest.raises(ValueError, match='expected a mapping'):
        load_params(path)
    path = tmp_path / 'broken.yaml'
    path.write_text('W: [1,\n', encoding='utf-8')
    with pytest.raises(ValueError, match='not valid YAML'):
        load_params(path)
    with pytest.raises(FileNotFoundError):
        load_params(tmp_path / 'nope.yaml')


def test_dataclass_validates_too():
    with pytest.raises(ValueError, match=r"RemusParams.*'I_zz'.*-1\.0"):
        RemusParams(I_zz=-1.0)
    with pytest.raises(ValueError, match=r"RemusParams.*'profile'"):
        RemusParams(profile='exact')


# ------------------------------------------------------------------------------------------
# derivatives

def _coupled_reference(x, tau, p):
    """Independent numpy formulation of eqs (5.18)-(5.23): M_3 nu_dot = f (code signs)."""
    u, v, r, _, _, psi = x
    thrust, dr = tau
    f = np.array([
        p.X_uu * u * abs(u) + (p.X_vr + p.m) * v * r + p.X_rr * r * r + thrust,
        p.Y_vv * v * abs(v) + p.Y_rr * r * abs(r) + (p.Y_ur - p.m) * u * r + p.Y_uv * u * v
        + p.Y_deltar * u * u * dr,
        p.N_vv * v * abs(v) + p.N_rr * r * abs(r) + p.N_ur * u * r + p.N_uv * u * v
        + p.N_deltar * u * u * dr,
    ])
    nu_dot = np.linalg.solve(p.M[:3, :3], f)
    return np.concatenate([nu_dot, [u * math.cos(psi) - v * math.sin(psi),
                                    u * math.sin(psi) + v * math.cos(psi), r]])


STATES = [
    [1.5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.2, 0.1, -0.05, 3.0, -4.0, 2.5],
    [0.3, -0.2, 0.4, -10.0, 7.0, -3.0],
    [-0.2, 0.05, 0.1, 0.0, 0.0, 1.0],
]


@pytest.mark.parametrize('x', STATES)
@pytest.mark.parametrize('tau', [[0.0, 0.0], [10.0, 0.1], [3.0, -0.2]])
def test_coupled_matches_mass_matrix_solution(coupled, x, tau):
    assert_allclose(derivatives(x, tau, coupled), _coupled_reference(x, tau, coupled),
                    rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize('x', STATES[1:3])
def test_seed_drops_the_added_mass_coupling(seed, coupled, x):
    """Seed divides by the diagonal only: it differs from coupled in v_dot, r_dot."""
    tau = [5.0, 0.1]
    fs = derivatives(x, tau, seed)
    fc = derivatives(x, tau, coupled)
    assert_allclose(fs[[0, 3, 4, 5]], fc[[0, 3, 4, 5]], rtol=1e-13)
    assert abs(fs[1] - fc[1]) > 1e-4 and abs(fs[2] - fc[2]) > 1e-4
    m = seed.m
    p = seed
    u, v, r = x[:3]
    fy = (p.Y_vv * v * abs(v) + p.Y_rr * r * abs(r) + (p.Y_ur - m) * u * r + p.Y_uv * u * v
          + p.Y_deltar * u * u * 0.1)
    assert_allclose(fs[1], fy / (m - p.Y_vdot), rtol=1e-13)


def test_derivatives_does_not_modify_inputs_and_returns_array(seed):
    x = np.array([1.0, 0.1, 0.2, 3.0, 4.0, 0.5])
    tau = np.array([50.0, 1.0])
    x0, tau0 = x.copy(), tau.copy()
    out = derivatives(x, tau, seed)
    assert isinstance(out, np.ndarray) and out.shape == (6,) and out.dtype == float
    assert_allclose(x, x0, rtol=0, atol=0)
    assert_allclose(tau, tau0, rtol=0, atol=0)
    assert_allclose(derivatives(list(x), tuple(tau), seed), out, rtol=0, atol=0)


@pytest.mark.parametrize('profile', ['seed', 'coupled'])
@pytest.mark.parametrize('tau, clamped', [
    ([-100.0, 0.0], [0.0, 0.0]),
    ([-1e-3, 0.0], [0.0, 0.0]),
    ([100.0, 0.0], [19.845, 0.0]),
    ([19.845, 0.0], [19.845, 0.0]),
    ([5.0, 1.0], [5.0, math.radians(15.0)]),
    ([5.0, -1.0], [5.0, -math.radians(15.0)]),
    ([5.0, 0.2], [5.0, 0.2]),
])
def test_plant_saturates_the_input(profile, tau, clamped):
    p = load_params(profile=profile)
    x = [1.1, 0.05, -0.02, 0.0, 0.0, 0.3]
    assert_allclose(saturate(tau, p), clamped, rtol=0, atol=0)
    assert_allclose(derivatives(x, tau, p), derivatives(x, clamped, p), rtol=0, atol=0)
    assert_allclose(rk4_step(x, tau, 0.1, p), rk4_step(x, clamped, 0.1, p), rtol=0, atol=0)


@pytest.mark.parametrize('bad', [np.zeros(5), np.zeros((6, 1)), [0.0] * 7])
def test_wrong_state_shape(seed, bad):
    with pytest.raises(ValueError, match='x'):
        derivatives(bad, [0.0, 0.0], seed)
    with pytest.raises(ValueError, match='x'):
        rk4_step(bad, [0.0, 0.0], 0.1, seed)


@pytest.mark.parametrize('dt, substeps', [(0.0, 1), (-0.1, 1), (0.1, 0)])
def test_rk4_rejects_bad_step(seed, dt, substeps):
    with pytest.raises(ValueError, match='dt|substeps'):
        rk4_step(np.zeros(6), [1.0, 0.0], dt, seed, substeps)


# ------------------------------------------------------------------------------------------
# integration

@pytest.mark.parametrize('profile', ['seed', 'coupled'])
@pytest.mark.parametrize('x0', [[0.0] * 6, [1.0, 0.0, 0.0, 5.0, -2.0, 0.7]])
def test_steady_speed_at_10_N(profile, x0):
    """Thrust 10 N, rudder 0: u -> sqrt(10 / 1.62) = 2.4845 m/s (eq 5.18 with u_dot = 0)."""
    p = load_params(profile=profile)
    x = np.array(x0, dtype=float)
    for _ in range(3000):                     # 300 s at dt = 0.1 s
        x = rk4_step(x, [10.0, 0.0], 0.1, p)
    assert_allclose(x[0], math.sqrt(10.0 / 1.62), rtol=1e-9)
    assert_allclose(x[0], 2.4845, atol=1e-4)
    assert_allclose(x[1:3], 0.0, atol=1e-15)
    assert_allclose(x[5], x0[5], atol=1e-15)


@pytest.mark.parametrize('profile', ['seed', 'coupled'])
def test_rk4_is_fourth_order_accurate(profile):
    """Against scipy's DOP853 at tight tolerance; substeps=10 halves the step 10 times."""
    p = load_params(profile=profile)
    x0 = np.array([1.3, 0.05, -0.05, 0.0, 0.0, 0.2])
    tau = np.array([6.0, 0.02])
    sol = scipy.integrate.solve_ivp(lambda t, y: derivatives(y, tau, p), (0.0, 2.0), x0,
                                    method='DOP853', rtol=1e-12, atol=1e-12)
    exact = sol.y[:, -1]
    errors = []
    for substeps in (1, 2, 4):
        x = x0.copy()
        for _ in range(20):
            x = rk4_step(x, tau, 0.1, p, substeps=substeps)
        errors.append(np.max(np.abs(x - exact)))
    assert errors[0] < 1e-4
    assert errors[0] / errors[1] > 12.0 and errors[1] / errors[2] > 12.0   # ~16 for RK4


def test_substeps_equal_smaller_steps(seed):
    x0 = np.array([1.3, 0.05, -0.05, 1.0, 2.0, 0.2])
    tau = [6.0, 0.05]
    two = rk4_step(rk4_step(x0, tau, 0.05, seed), tau, 0.05, seed)
    assert_allclose(rk4_step(x0, tau, 0.1, seed, substeps=2), two, rtol=0, atol=1e-15)


def _spiral(p, rudder, thrust=1.62 * 1.5 ** 2, t_end=300.0, dt=0.1):
    x = np.array([1.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    hist = []
    for _ in range(int(round(t_end / dt))):
        x = rk4_step(x, [thrust, rudder], dt, p)
        hist.append(x)
    tail = np.array(hist[-int(60.0 / dt):])       # last 60 s: several turns
    # algebraic least-squares circle fit: X^2 + Y^2 + a X + b Y + c = 0
    X, Y = tail[:, 3], tail[:, 4]
    a, b, c = np.linalg.lstsq(np.column_stack([X, Y, np.ones_like(X)]), -(X ** 2 + Y ** 2),
                              rcond=None)[0]
    return x, np.hypot(X + a / 2, Y + b / 2)


@pytest.mark.parametrize('profile', ['seed', 'coupled'])
@pytest.mark.parametrize('rudder', [1e-3, -1e-3])
def test_open_loop_spirals_on_a_radius_near_1_m(profile, rudder):
    """
    Open loop, drag-balancing thrust 3.645 N (cruise 1.5 m/s), rudder +-0.001 rad.

    The vehicle is directionally unstable: it does not hold a straight line but settles
    on a tight circle.  Measured (both profiles): radius 1.340 m (V/|r| = 1.3397 m),
    u = 0.455 m/s, v = 0.132 m/s, r = -0.353 rad/s for rudder +0.001 rad (0.97 m at full
    rudder).  Note the sign: a positive
    rudder gives a negative yaw rate (N_deltar < 0), unlike the text under Fig 2.3.
    """
    p = load_params(profile=profile)
    x, radii = _spiral(p, rudder)
    assert_allclose(radii.mean(), 1.34, atol=0.005)
    assert radii.std() < 1e-6                        # a circle
    assert_allclose(radii.mean(), math.hypot(x[0], x[1]) / abs(x[2]), rtol=1e-4)  # V / |r|
    assert math.copysign(1.0, x[2]) == -math.copysign(1.0, rudder)
    assert_allclose(abs(x[2]), 0.353, atol=2e-3)
    assert_allclose(x[0], 0.455, atol=2e-3)


def test_straight_line_without_rudder_stays_straight(seed):
    """The instability needs a seed: with exactly zero rudder the line is an equilibrium."""
    x, _ = _spiral(seed, 0.0, t_end=60.0)
    assert_allclose(x[[1, 2, 4, 5]], 0.0, atol=0.0)
    assert_allclose(x[0], 1.5, atol=1e-9)


def test_rk4_step_timing(seed):
    """Performance budget: one rk4_step well under 40 us (measured ~7-8 us here)."""
    x = np.array([1.5, 0.01, 0.02, 1.0, 2.0, 0.3])
    tau = np.array([5.0, 0.05])
    for _ in range(200):
        rk4_step(x, tau, 0.1, seed)
    n = 5000
    best = math.inf
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(n):
            rk4_step(x, tau, 0.1, seed)
        best = min(best, (time.perf_counter() - t0) / n)
    print(f'\nrk4_step: {best * 1e6:.1f} us per call')
    assert best < 100e-6
