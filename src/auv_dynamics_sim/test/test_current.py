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

"""The ocean current field (auv_dynamics_sim.current): constant and bounded random walk."""

import math

from auv_dynamics_sim.current import CurrentConfig, CurrentField, validate_current
import numpy as np
from numpy.testing import assert_allclose
import pytest

D2R = math.pi / 180.0


def _walk(**kw):
    """
    Build SIMremus100's current (MSS), with ``kw`` overriding its settings.

    0.5 m/s toward 30 deg, T = (100, 200) s, sigma = (0.007 (m/s)/sqrt(s),
    0.5 deg/sqrt(s)), limits [0.3, 0.8] m/s, [10, 50] deg, h = 1 s.
    """
    base = {'model': 'random_walk', 'speed': 0.5, 'direction': 30 * D2R,
            'speed_sigma': 0.007, 'direction_sigma': 0.5 * D2R, 'speed_tau': 100.0,
            'direction_tau': 200.0, 'speed_limits': (0.3, 0.8),
            'direction_limits': (10 * D2R, 50 * D2R), 'sample_interval': 1.0, 'seed': 3,
            'dt': 0.05}
    base.update(kw)
    return CurrentConfig(**base)


def test_constant_current_is_speed_times_direction():
    f = CurrentField(CurrentConfig(speed=0.3, direction=90 * D2R, dt=0.05))
    for k in (0, 1, 10_000):
        assert_allclose(f.current_at(k), (0.0, 0.3), atol=1e-16)
    assert f.speed_direction_at(7) == (0.3, 90 * D2R)
    assert CurrentConfig().still and not _walk().still
    assert CurrentField(CurrentConfig()).current_at(5) == (0.0, 0.0)


def test_first_samples_are_the_exact_gauss_markov_step():
    """
    The first samples are the exact Gauss-Markov step of the seed's draws.

    X_1 = mean + e^(-h/T) (X_0 - mean) + sigma sqrt(T/2 (1 - e^(-2h/T))) w_0 with w_0 the
    seed's first counter-based draw; X_0 = the mean (also the initial value).
    """
    f = CurrentField(_walk(speed_limits=None, direction_limits=None))
    w = np.random.default_rng((3, 0xC0FFEE, 0)).standard_normal((1024, 2))
    std = np.array([0.007 * math.sqrt(50.0 * (1 - math.exp(-2 / 100))),
                    0.5 * D2R * math.sqrt(100.0 * (1 - math.exp(-2 / 200)))])
    x1 = np.array([0.5, 30 * D2R]) + std * w[0]
    x2 = np.array([0.5, 30 * D2R]) + np.exp([-1 / 100, -1 / 200]) * (x1 - [0.5, 30 * D2R]) \
        + std * w[1]
    assert_allclose(f.speed_direction_at(0), (0.5, 30 * D2R), rtol=0, atol=0)
    assert_allclose(f.speed_direction_at(20), x1, rtol=1e-15)     # t = 1 s = sample 1
    assert_allclose(f.speed_direction_at(40), x2, rtol=1e-15)
    assert_allclose(f.speed_direction_at(10), (np.array([0.5, 30 * D2R]) + x1) / 2,
                    rtol=1e-15)                                   # linear in between
    V, beta = f.speed_direction_at(20)
    assert_allclose(f.current_at(20), (V * math.cos(beta), V * math.sin(beta)), rtol=1e-15)


def test_value_at_a_step_does_not_depend_on_the_call_order():
    ks = np.random.default_rng(0).permutation(np.arange(0, 30_000, 7))
    a = CurrentField(_walk())
    b = CurrentField(_walk())
    got = {int(k): a.current_at(int(k)) for k in ks}          # random order
    for k in sorted(got):                                       # in order, fresh field
        assert b.current_at(k) == got[k]
    assert CurrentField(_walk(seed=4)).current_at(19_999) != b.current_at(19_999)


def test_walk_is_bounded_and_slowly_varying():
    f = CurrentField(_walk())
    sd = np.array([f.speed_direction_at(k) for k in range(0, 40_000, 20)])   # 2000 s
    assert sd[:, 0].min() >= 0.3 and sd[:, 0].max() <= 0.8
    assert sd[:, 1].min() >= 10 * D2R and sd[:, 1].max() <= 50 * D2R
    # slowly varying: per 1 s sample the speed moves by ~sigma sqrt(h) = 7 mm/s
    assert np.max(np.abs(np.diff(sd[:, 0]))) < 6 * 0.007
    assert sd[:, 0].std() > 0.01                                # it does vary


def test_undamped_walk_spreads_as_sigma_sqrt_t():
    """T = inf: a random walk, std of X(t) - X(0) = sigma sqrt(t) (over 400 seeds)."""
    ends = [CurrentField(_walk(speed_tau=math.inf, speed_limits=None, direction_limits=None,
                               seed=s)).speed_direction_at(2000)[0] - 0.5
            for s in range(400)]                                 # t = 100 s
    assert_allclose(np.std(ends), 0.007 * math.sqrt(100.0), rtol=0.12)
    assert abs(np.mean(ends)) < 3 * 0.007 * math.sqrt(100.0) / math.sqrt(400)


def test_t_must_match_the_step():
    f = CurrentField(_walk())
    assert f.current_at(10, 0.5) == f.current_at(10)
    with pytest.raises(ValueError, match=r'current_at: t: expected k dt = 0.500000 s for '
                                         r'k = 10, found 0.6'):
        f.current_at(10, 0.6)
    with pytest.raises(ValueError, match=r'step k: expected an integer >= 0, found -1'):
        f.current_at(-1)
    assert_allclose(f.history(3)[2], f.current_at(2))


@pytest.mark.parametrize('kw, msg', [
    ({'model': 'tidal'}, r"current.model: expected one of \['constant', 'random_walk'\], "
                         r"found 'tidal'"),
    ({'speed': -0.1}, r'current.speed: expected a finite number >= 0, found -0.1'),
    ({'speed': float('nan')}, r'current.speed: expected a finite number >= 0, found nan'),
    ({'direction': float('inf')}, r'current.direction: expected a finite number, found inf'),
    ({'speed_tau': 0.0}, r'current.speed_tau: expected a number > 0, found 0.0'),
    ({'sample_interval': 0.0}, r'current.sample_interval: expected a finite number > 0'),
    ({'seed': -1}, r'current.seed: expected an integer >= 0, found -1'),
    ({'speed_limits': (0.6, 0.8)}, r'current.speed_limits: expected min <= speed \(0.5 m/s\) '
                                   r'<= max, found \(0.6, 0.8\)'),
    ({'speed_limits': (-0.1, 0.8)}, r'current.speed_limits: expected min >= 0 m/s'),
    ({'speed_limits': (0.1,)}, r'current.speed_limits: expected \(min, max\) in m/s'),
    ({'direction_limits': (-3.0, 1.0)}, r'current.direction_limits: expected within '
                                        r'direction \+- pi'),
])
def test_bad_configs_are_rejected_with_one_line(kw, msg):
    with pytest.raises(ValueError, match=msg) as ei:
        CurrentField(_walk(**kw))
    assert '\n' not in str(ei.value)
    with pytest.raises(ValueError, match=msg):
        validate_current(_walk(**kw))


def test_dynamics_node_parameters_build_the_same_field():
    """The dynamics node's current_* parameters (what the runner uses too)."""
    from auv_dynamics_sim import params as P
    flat = {'index': 0, 'dt': 0.05, 'current_model': 'random_walk', 'current_speed': 0.5,
            'current_direction': 30 * D2R, 'current_speed_sigma': 0.007,
            'current_direction_sigma': 0.5 * D2R, 'current_speed_tau': 100.0,
            'current_direction_tau': 0.0, 'current_speed_limits': [0.3, 0.8],
            'current_direction_limits': [], 'current_seed': 3}
    cfg = P.build_current(flat, '/auv0/dynamics_sim')
    assert cfg.direction_tau == math.inf and cfg.direction_limits is None
    assert cfg.speed_limits == (0.3, 0.8) and cfg.dt == 0.05
    a = CurrentField(cfg)
    b = CurrentField(_walk(direction_tau=math.inf, direction_limits=None))
    assert a.current_at(12_345) == b.current_at(12_345)
    still = P.build_current({'index': 0}, 'x')
    assert still.still and CurrentField(still).current_at(3) == (0.0, 0.0)
    with pytest.raises(ValueError, match=r'^/auv0/dynamics_sim: parameter current_model: '
                                         r"expected one of 'constant', 'random_walk'"):
        P.build_current({'index': 0, 'current_model': 'tidal'}, '/auv0/dynamics_sim')


def test_sim_clock_parameters_build_the_field_of_the_dynamics():
    """The sim clock publishes /ocean/current from the same current_* parameters."""
    from auv_dynamics_sim import params as P
    water = {'dt': 0.05, 'current_model': 'random_walk', 'current_speed': 0.5,
             'current_direction': 30 * D2R, 'current_speed_sigma': 0.007,
             'current_direction_sigma': 0.5 * D2R, 'current_seed': 3}
    dyn = P.build({'index': 1, 'profile': 'fossen', **water}, '/auv1/dynamics_sim')
    clock = P.build_clock({'n_steps': 10, **water}, '/sim_clock')
    assert dyn.current == clock.current and dyn.current.model == 'random_walk'
    assert dyn.initial_state.shape == (8,)
    assert CurrentField(dyn.current).current_at(777) == CurrentField(clock.current).current_at(
        777)
    assert P.build_clock({'n_steps': 10}).current.still
    with pytest.raises(ValueError, match=r'^/sim_clock: parameter current_speed: expected '):
        P.build_clock({'n_steps': 10, 'current_speed': -1.0}, '/sim_clock')


def test_dynamics_node_initial_state_is_sized_by_the_profile():
    from auv_dynamics_sim import params as P
    x6 = [1.5, 0.0, 0.0, 2.0, 3.0, 0.5]
    cfg = P.build({'index': 0, 'profile': 'fossen', 'initial_state': x6})
    x0 = cfg.initial_state
    assert cfg.params.n_states == 8 and x0.shape == (8,)
    assert_allclose(x0[:6], x6)
    assert x0[6] == 0.0 and x0[7] > 0.0
    cfg = P.build({'index': 0, 'initial_state': x6})
    assert cfg.params.n_states == 6 and cfg.initial_state.shape == (6,)
