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

"""Sonar contact model: gating, geometry, ping interval, determinism, statistics."""

import math
import subprocess
import sys

from auv_common.core.frames import Contact, target_from_contact
import numpy as np
from numpy.testing import assert_allclose
import pytest
from target_sim.sonar import SonarConfig, SonarModel, validate_sonar

D = math.radians


def test_noise_free_contact_geometry():
    s = SonarModel()
    assert s.cfg.range_noise_std == 0.0 and s.cfg.p_detect == 1.0
    # heading 90 deg, target at true bearing 60 deg, 10 m: relative bearing +30 (starboard)
    xt, yt = 5.0, 10 * math.sin(D(60))
    (c,) = s.measure(7, 0.7, 1, 0.0, 0.0, D(90), xt, yt)
    assert isinstance(c, Contact)
    assert_allclose([c.stamp, c.rng, c.rel_bearing], [0.7, 10.0, D(30)], atol=1e-12)
    assert_allclose(target_from_contact(0.0, 0.0, D(90), c.rng, c.rel_bearing), (xt, yt),
                    atol=1e-12)


@pytest.mark.parametrize('dist, n', [(0.0, 1), (49.999, 1), (50.0, 1), (50.001, 0),
                                     (500.0, 0)])
def test_range_gating(dist, n):
    s = SonarModel(SonarConfig(detection_radius=50.0))
    cs = s.measure(0, 0.0, 0, 3.0, 4.0, 0.3, 3.0 + dist * math.cos(1.0),
                   4.0 + dist * math.sin(1.0))
    assert len(cs) == n


def test_ping_interval():
    s = SonarModel(SonarConfig(ping_interval_steps=3))
    hits = [k for k in range(10) if s.measure(k, 0.1 * k, 0, 0, 0, 0, 5, 5)]
    assert hits == [0, 3, 6, 9]


def noisy():
    return SonarConfig(detection_radius=200.0, range_noise_std=2.0,
                       bearing_noise_std=D(2.0), p_detect=0.7)


def grid():
    return [(k, i) for k in range(40) for i in range(4)]


def measure_all(model, order):
    out = {}
    for k, i in order:
        out[(k, i)] = model.measure(k, 0.1 * k, i, 10.0 * i, 0.0, 0.5, 60.0, 80.0)
    return out


def test_determinism_regardless_of_call_order():
    order = grid()
    a = measure_all(SonarModel(noisy(), seed=11), order)
    shuffled = list(order)
    np.random.default_rng(0).shuffle(shuffled)
    m = SonarModel(noisy(), seed=11)
    b = measure_all(m, shuffled)
    b_again = measure_all(m, order[::-1])           # same model, called again
    assert a == b == b_again
    assert 0 < sum(len(v) for v in a.values()) < len(order)
    c = measure_all(SonarModel(noisy(), seed=12), order)
    assert a != c                                   # the seed matters


def test_same_draws_in_a_fresh_process():
    code = ('from target_sim.sonar import SonarConfig, SonarModel\n'
            'import math\n'
            'm = SonarModel(SonarConfig(range_noise_std=2.0, bearing_noise_std=0.03,'
            ' p_detect=0.7), seed=5)\n'
            'print(repr(m.measure(17, 1.7, 2, 0.0, 0.0, 0.0, 30.0, 40.0)))\n')
    r = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                       timeout=60, check=True)
    m = SonarModel(SonarConfig(range_noise_std=2.0, bearing_noise_std=0.03, p_detect=0.7),
                   seed=5)
    assert r.stdout.strip() == repr(m.measure(17, 1.7, 2, 0.0, 0.0, 0.0, 30.0, 40.0))


def test_detection_probability_and_noise_statistics():
    cfg = SonarConfig(detection_radius=500.0, range_noise_std=2.0,
                      bearing_noise_std=D(1.0), p_detect=0.3)
    s = SonarModel(cfg, seed=3)
    n = 6000
    true_r = 100.0
    cs = [s.measure(k, 0.1 * k, 0, 0.0, 0.0, 0.0, true_r, 0.0) for k in range(n)]
    got = [c[0] for c in cs if c]
    frac = len(got) / n
    sigma = math.sqrt(0.3 * 0.7 / n)
    assert abs(frac - 0.3) < 4 * sigma
    r = np.array([c.rng for c in got])
    b = np.array([c.rel_bearing for c in got])
    assert abs(r.mean() - true_r) < 4 * 2.0 / math.sqrt(len(r))
    assert_allclose(r.std(), 2.0, rtol=0.08)
    assert abs(b.mean()) < 4 * D(1.0) / math.sqrt(len(b))
    assert_allclose(b.std(), D(1.0), rtol=0.08)
    # vehicles draw independently
    other = [bool(s.measure(k, 0.1 * k, 1, 0.0, 0.0, 0.0, true_r, 0.0)) for k in range(n)]
    agree = np.mean(np.array(other) == np.array([bool(c) for c in cs]))
    assert abs(agree - (0.3 ** 2 + 0.7 ** 2)) < 0.05


def test_range_never_negative():
    s = SonarModel(SonarConfig(range_noise_std=5.0), seed=1)
    r = [s.measure(k, 0.0, 0, 0.0, 0.0, 0.0, 0.5, 0.0)[0].rng for k in range(300)]
    assert min(r) == 0.0


@pytest.mark.parametrize('kwargs, match', [
    ({'detection_radius': 0.0}, 'detection_radius.*> 0.*found 0.0'),
    ({'range_noise_std': -1.0}, 'range_noise_std.*found -1.0'),
    ({'bearing_noise_std': float('nan')}, 'bearing_noise_std'),
    ({'p_detect': 0.0}, 'p_detect.*\\(0, 1\\].*found 0.0'),
    ({'p_detect': 1.5}, 'p_detect.*found 1.5'),
    ({'ping_interval_steps': 0}, 'ping_interval_steps.*found 0'),
    ({'ping_interval_steps': 2.0}, 'ping_interval_steps.*found 2.0'),
])
def test_config_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        validate_sonar(SonarConfig(**kwargs))
    with pytest.raises(ValueError, match=match):
        SonarModel(SonarConfig(**kwargs))


def test_argument_errors():
    with pytest.raises(ValueError, match='seed.*found -1'):
        SonarModel(seed=-1)
    s = SonarModel()
    with pytest.raises(ValueError, match='k expected.*found -1'):
        s.measure(-1, 0.0, 0, 0, 0, 0, 1, 1)
    with pytest.raises(ValueError, match='index expected.*found 1.5'):
        s.measure(0, 0.0, 1.5, 0, 0, 0, 1, 1)
    with pytest.raises(TypeError):                 # the stamp is not optional
        s.measure(0, 0, 0.0, 0.0, 0.0, 1.0, 1.0)
