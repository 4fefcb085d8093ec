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
Sonar contact model (pure, no ROS).

The thesis assumes "that this information [range and relative bearing] is available to
each tracking vehicle" (section 3.1) once the target is within the detection range of
Fig 5.1.  This model adds, optionally, Gaussian range and bearing noise, a detection
probability per ping and a ping interval.  Noise-free and certain by default.

Determinism: the random draws of vehicle ``index`` at step ``k`` come from
``numpy.random.default_rng((seed, index, k))`` and always in the same order (uniform
for detection, then range noise, then bearing noise), so the contacts depend only on
``(seed, index, k)`` and the geometry, never on call order or on which other vehicles
were measured.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from numbers import Integral, Real

from auv_common.core.frames import Contact
from auv_common.core.util import wrap_scalar
import numpy as np

__all__ = ['SonarConfig', 'validate_sonar', 'SonarModel', 'Contact']


@dataclass(frozen=True)
class SonarConfig:
    """
    Sonar parameters.

    Attributes
    ----------
    detection_radius : float
        Maximum true range (m) at which the target can be detected (> 0).
    range_noise_std : float
        Standard deviation of the additive range noise (m, >= 0).
    bearing_noise_std : float
        Standard deviation of the additive relative-bearing noise (rad, >= 0).
    p_detect : float
        Probability (0..1] that a ping with the target in range yields a contact.
    ping_interval_steps : int
        A ping every this many steps (1 = every step), at steps ``k % interval == 0``.

    """

    detection_radius: float = 100.0
    range_noise_std: float = 0.0
    bearing_noise_std: float = 0.0
    p_detect: float = 1.0
    ping_interval_steps: int = 1


def validate_sonar(cfg: SonarConfig) -> SonarConfig:
    """Check a :class:`SonarConfig`; raise ``ValueError`` naming the bad quantity."""
    def bad(name, expected):
        return ValueError(f'sonar.{name}: expected {expected}, found '
                          f'{getattr(cfg, name)!r}')

    def num(v):
        return isinstance(v, Real) and not isinstance(v, bool) and math.isfinite(v)

    if not (num(cfg.detection_radius) and cfg.detection_radius > 0.0):
        raise bad('detection_radius', 'a finite number > 0 m')
    if not (num(cfg.range_noise_std) and cfg.range_noise_std >= 0.0):
        raise bad('range_noise_std', 'a finite number >= 0 m')
    if not (num(cfg.bearing_noise_std) and cfg.bearing_noise_std >= 0.0):
        raise bad('bearing_noise_std', 'a finite number >= 0 rad')
    if not (num(cfg.p_detect) and 0.0 < cfg.p_detect <= 1.0):
        raise bad('p_detect', 'a probability in (0, 1]')
    n = cfg.ping_interval_steps
    if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
        raise bad('ping_interval_steps', 'an integer >= 1')
    return cfg


class SonarModel:
    """
    Contacts of one sonar per vehicle; stateless apart from the configuration.

    Parameters
    ----------
    cfg : SonarConfig
        Validated here.
    seed : int
        Scenario seed (>= 0).

    """

    def __init__(self, cfg: SonarConfig | None = None, seed: int = 0):
        self.cfg = validate_sonar(cfg if cfg is not None else SonarConfig())
        if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
            raise ValueError(f'sonar seed: expected an integer >= 0, found {seed!r}')
        self.seed = int(seed)
        c = self.cfg
        self._random = c.p_detect < 1.0 or c.range_noise_std > 0.0 or c.bearing_noise_std > 0.0

    def is_ping(self, k: int) -> bool:
        """Return True when step ``k`` is a ping step."""
        return k % self.cfg.ping_interval_steps == 0

    def draws(self, k: int, index: int) -> tuple[float, float, float]:
        """
        Return the three random numbers of (vehicle ``index``, step ``k``).

        ``(uniform in [0, 1), standard normal for range, standard normal for bearing)``.
        """
        g = np.random.default_rng((self.seed, index, k))
        u = float(g.random())
        zr, zb = g.standard_normal(2)
        return u, float(zr), float(zb)

    def measure(self, k: int, stamp: float, index: int, X: float, Y: float, psi: float,
                xt: float, yt: float) -> list[Contact]:
        """
        Contacts of vehicle ``index`` at step ``k`` (0 or 1 of them).

        Parameters
        ----------
        k : int
            Step number (>= 0); selects ping steps and the random draws.
        stamp : float
            Sim time of the step (s), copied to ``Contact.stamp``.
        index : int
            Vehicle index (>= 0).
        X, Y, psi : float
            Vehicle position (m) and heading (rad).
        xt, yt : float
            True target position (m).

        Returns
        -------
        list of Contact
            Empty when step k is not a ping step, the true range exceeds
            ``detection_radius``, or the detection draw fails.  Otherwise one contact:
            range = true range + N(0, range_noise_std) (clipped at 0), relative bearing
            = ``wrap(psi - atan2(yt - Y, xt - X) + N(0, bearing_noise_std))`` (eq (6.1)).

        """
        if isinstance(k, bool) or not isinstance(k, Integral) or k < 0:
            raise ValueError(f'SonarModel.measure: k expected an integer >= 0, found {k!r}')
        if isinstance(index, bool) or not isinstance(index, Integral) or index < 0:
            raise ValueError(f'SonarModel.measure: index expected an integer >= 0, '
                             f'found {index!r}')
        if not self.is_ping(k):
            return []
        dx = xt - X
        dy = yt - Y
        rng = math.hypot(dx, dy)
        if rng > self.cfg.detection_radius:
            return []
        rel = wrap_scalar(psi - math.atan2(dy, dx)) if rng > 0.0 else 0.0
        if self._random:
            u, zr, zb = self.draws(int(k), int(index))
            if u >= self.cfg.p_detect:
                return []
            rng = max(0.0, rng + self.cfg.range_noise_std * zr)
            rel = wrap_scalar(rel + self.cfg.bearing_noise_std * zb)
        return [Contact(float(stamp), rng, rel)]
