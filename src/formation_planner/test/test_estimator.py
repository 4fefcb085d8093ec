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

"""Target estimator: finite difference (thesis 4.7) and constant-velocity Kalman filter."""

import math

from formation_planner.estimator import (
    Contact, EstimatorConfig, polar_measurement_cov, TargetEstimate, TargetEstimator,
    validate_estimator)
import numpy as np
from numpy.testing import assert_allclose
import pytest

VX, VY = 1.2, -0.5
X0, Y0 = 3.0, -4.0


def truth(t):
    return X0 + VX * t, Y0 + VY * t


def test_contact_is_frozen():
    c = Contact(0.3, 10.0, 0.2)
    with pytest.raises(AttributeError):
        c.rng = 3.0


@pytest.mark.parametrize('baseline', [1, 3])
def test_finite_difference_exact_for_cv_target(baseline):
    est = TargetEstimator(EstimatorConfig(method='finite_difference', fd_baseline=baseline))
    assert est.predict(0.0) is None and est.estimate() is None
    est.update(truth(0.0), 0.0)
    e = est.predict(0.0)
    assert (e.heading, e.speed, e.cov) == (None, None, None)     # velocity unknown
    assert_allclose((e.x, e.y), truth(0.0))
    assert_allclose((est.predict(5.0).x, est.predict(5.0).y), truth(0.0))  # holds position
    for k in range(1, 20):
        t = 0.1 * k
        est.update(truth(t), t)
        e = est.predict(t)
        assert_allclose([e.speed, e.heading], [math.hypot(VX, VY), math.atan2(VY, VX)],
                        rtol=1e-9)
        assert_allclose((e.x, e.y), truth(t), atol=1e-12)
    # coasting between contacts: constant velocity
    e = est.predict(3.75)
    assert_allclose((e.x, e.y), truth(3.75), atol=1e-9)
    assert e.stamp == 3.75


def test_finite_difference_robust_to_missed_contact():
    est = TargetEstimator()
    for t in (0.0, 0.1, 0.3, 0.4, 1.0):     # 0.2 and 0.5 .. 0.9 missed
        est.update(truth(t), t)
        if t > 0.0:
            e = est.predict(t)
            assert_allclose(e.velocity, (VX, VY), rtol=1e-9)
    assert_allclose(est.estimate().velocity, (VX, VY), rtol=1e-9)
    assert est.estimate().stamp == 1.0


def test_finite_difference_stationary_target_and_same_stamp():
    est = TargetEstimator()
    est.update((5.0, 5.0), 0.0)
    est.update((5.0, 5.0), 0.1)
    e = est.predict(0.2)
    assert e.speed == 0.0 and e.heading is None     # a stopped target has no heading
    assert e.velocity_known and e.velocity == (0.0, 0.0)
    est.update((6.0, 5.0), 0.2)
    est.update((5.1, 5.0), 0.2)                      # same stamp: replaces the previous one
    assert_allclose(est.predict(0.2).velocity, (1.0, 0.0), atol=1e-12)


def test_decreasing_stamp_rejected():
    est = TargetEstimator()
    est.update((0.0, 0.0), 1.0)
    with pytest.raises(ValueError, match='stamp.*>= 1.0.*found 0.5'):
        est.update((0.0, 0.0), 0.5)


@pytest.mark.parametrize('kwargs, match', [
    ({'method': 'ekf'}, "estimator.method.*'ekf'"),
    ({'fd_baseline': 0}, 'fd_baseline.*found 0'),
    ({'fd_baseline': 1.5}, 'fd_baseline.*found 1.5'),
    ({'q': -1.0}, 'estimator.q.*>= 0.*found -1.0'),
    ({'min_meas_std': 0.0}, 'min_meas_std.*> 0.*found 0.0'),
    ({'range_noise_std': float('nan')}, 'range_noise_std'),
    ({'init_vel_std': float('inf')}, 'init_vel_std'),
])
def test_estimator_config_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        validate_estimator(EstimatorConfig(**kwargs))
    with pytest.raises(ValueError, match=match):
        TargetEstimator(EstimatorConfig(**kwargs))


def test_polar_measurement_cov():
    R = polar_measurement_cov(100.0, 0.0, 2.0, 0.01)
    assert_allclose(R, np.diag([4.0, 1.0]), atol=1e-12)
    R = polar_measurement_cov(100.0, math.pi / 2, 2.0, 0.01)
    assert_allclose(R, np.diag([1.0, 4.0]), atol=1e-12)
    R = polar_measurement_cov(10.0, 0.7, 0.0, 0.0, min_std=0.1)
    assert_allclose(R, 0.01 * np.eye(2), atol=1e-15)
    R = polar_measurement_cov(50.0, -2.1, 1.0, 0.05)
    assert_allclose(R, R.T)
    assert np.all(np.linalg.eigvalsh(R) > 0)
    assert_allclose(sorted(np.linalg.eigvalsh(R)), [1.0, 6.25])


def test_kalman_converges_with_noise_and_reports_uncertainty():
    sr, sb = 1.0, math.radians(1.0)
    cfg = EstimatorConfig(method='kalman', q=1e-4, range_noise_std=sr, bearing_noise_std=sb)
    est = TargetEstimator(cfg)
    rng = np.random.default_rng(7)
    obs = (0.0, -60.0)          # observer position, the target is ~60 m away
    traces = []
    for k in range(600):
        t = 0.1 * k
        xt, yt = truth(t)
        r = math.hypot(xt - obs[0], yt - obs[1]) + sr * rng.standard_normal()
        b = math.atan2(yt - obs[1], xt - obs[0]) + sb * rng.standard_normal()
        z = (obs[0] + r * math.cos(b), obs[1] + r * math.sin(b))
        est.update(z, t, polar_measurement_cov(r, b, sr, sb, cfg.min_meas_std))
        e = est.predict(t)
        if k == 0:
            assert e.heading is None and e.speed is None      # one contact: unknown
        else:
            assert e.speed is not None
        traces.append(np.trace(e.cov))
    e = est.estimate()
    assert_allclose(e.velocity, (VX, VY), atol=0.05)
    assert_allclose((e.x, e.y), truth(59.9), atol=1.5)
    assert traces[-1] < 0.05 * traces[0]                # the covariance has shrunk
    sd_v = math.sqrt(e.cov[2, 2])
    assert 1e-3 < sd_v < 0.05                           # and it says how good it is
    # coasting: the covariance grows monotonically with the prediction horizon
    tr = [np.trace(est.predict(59.9 + h).cov) for h in (0.0, 1.0, 5.0, 20.0)]
    assert np.all(np.diff(tr) > 0)
    # a new contact shrinks it again
    xt, yt = truth(80.0)
    before = np.trace(est.predict(80.0).cov)
    est.update((xt, yt), 80.0)
    assert np.trace(est.predict(80.0).cov) < before


def test_kalman_noise_free_gets_exact_velocity_quickly():
    est = TargetEstimator(EstimatorConfig(method='kalman', q=1e-3, min_meas_std=1e-3))
    for k in range(30):
        est.update(truth(0.1 * k), 0.1 * k)
    e = est.estimate()
    assert_allclose(e.velocity, (VX, VY), atol=1e-3)
    assert_allclose((e.x, e.y), truth(2.9), atol=1e-3)
    assert est.last_stamp == pytest.approx(2.9)


def test_kalman_predict_does_not_change_state():
    est = TargetEstimator(EstimatorConfig(method='kalman'))
    est.update((1.0, 2.0), 0.0)
    est.update((1.2, 2.0), 0.1)
    a = est.predict(0.5)
    est.predict(100.0)
    b = est.predict(0.5)
    assert_allclose([a.x, a.y, a.speed], [b.x, b.y, b.speed])
    assert_allclose(a.cov, b.cov)
    with pytest.raises(ValueError, match='meas_cov.*\\(2, 2\\)'):
        est.update((1.0, 1.0), 0.2, np.eye(3))


def test_target_estimate_extrapolate_and_cov_checks():
    e = TargetEstimate(1.0, 10.0, 20.0, math.pi / 2, 2.0, None)
    f = e.extrapolate(3.5)
    assert_allclose((f.stamp, f.x, f.y), (3.5, 10.0, 25.0), atol=1e-12)
    assert e.extrapolate(1.0) is e
    u = TargetEstimate(1.0, 10.0, 20.0)                 # unknown velocity: holds position
    assert (u.extrapolate(9.0).x, u.extrapolate(9.0).y) == (10.0, 20.0)
    P = np.diag([1.0, 1.0, 0.1, 0.1])
    c = TargetEstimate(0.0, 0.0, 0.0, 0.0, 1.0, P)
    assert not c.cov.flags.writeable
    grown = c.extrapolate(2.0, q=0.01).cov
    assert_allclose(grown[0, 0], 1.0 + 4 * 0.1 + 0.01 * 8 / 3)
    assert_allclose(grown[0, 2], 2 * 0.1 + 0.01 * 2)
    with pytest.raises(ValueError, match='cov.*\\(4, 4\\).*\\(2, 2\\)'):
        TargetEstimate(0.0, 0.0, 0.0, cov=np.eye(2))


@pytest.mark.parametrize('cov, defect', [
    (np.eye(4), None),
    (np.diag([1.0, 2.0, 0.0, 0.0]), None),
    (np.diag([1.0, math.nan, 1.0, 1.0]), 'nan'),
    (np.array([[1.0, 0.5, 0, 0], [0.0, 1.0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]]), 'bad_cov'),
    (np.diag([1.0, -1.0, 1.0, 1.0]), 'bad_cov'),
])
def test_covariance_defect(cov, defect):
    from formation_planner.estimator import covariance_defect
    assert covariance_defect(cov) == defect
