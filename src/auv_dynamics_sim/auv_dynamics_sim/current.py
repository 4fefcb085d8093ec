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

r"""
Ocean current field of a run: constant, or a slowly varying bounded random walk (no ROS).

The current is horizontal, spatially uniform and irrotational, given in the ``map`` frame
as ``(Vx, Vy)`` m/s = ``V (cos beta, sin beta)``: speed ``V`` and the direction ``beta``
the water moves **toward**, counter-clockwise from the map x axis.  The dynamics take it
as ``current=(Vx, Vy)`` (:func:`auv_dynamics_sim.model.rk4_step`), held over a step.

Models (:class:`CurrentConfig`)
-------------------------------
``'constant'``
    ``V`` and ``beta`` for the whole run.
``'random_walk'``
    MSS ``oceanCurrents.m`` ``'stochastic'`` (used by ``SIMremus100.m``; Fossen's
    Handbook, section 10.3 of the edition it cites): speed and direction are independent
    first-order Gauss-Markov processes ``dX = -(X - mean)/T dt + sigma dW`` around their
    means (the configured ``speed``, ``direction``, also the initial values),
    discretised exactly over the sample interval ``h``::

        X_{j+1} = mean + e^{-h/T} (X_j - mean) + sigma sqrt(T/2 (1 - e^{-2h/T})) w_j

    with ``w_j`` standard normal, then saturated to ``[min, max]`` (bounded); between the
    samples ``j h`` the values are interpolated linearly (as MSS).  ``T = inf`` is the
    undamped limit, a bounded random walk (``e^{-h/T} = 1``, noise std ``sigma sqrt(h)``).
    SIMremus100 uses ``h = 1 s``, ``T = (100, 200) s``, ``sigma = (0.007 (m/s)/sqrt(s),
    0.5 deg/sqrt(s))``, limits ``[0.3, 0.8] m/s`` and ``[10, 50] deg`` around 0.5 m/s,
    30 deg.

Determinism
-----------
:meth:`CurrentField.current_at` depends only on the configuration and the step ``k``
(``t_k = k dt``), never on the order or number of calls: the noise of sample ``j`` is
drawn from a counter-based generator, ``numpy.random.default_rng((seed, 0xC0FFEE,
j // 1024))`` block ``j % 1024`` (as :mod:`auv_acomms.channel` and
:mod:`target_sim.sonar` draw theirs), and the samples are always built in order from
``j = 0``.  So the monolithic runner and every dynamics node of the graph, each holding
its own :class:`CurrentField`, apply the same water at the same step.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from numbers import Integral, Real

import numpy as np

MODELS = ('constant', 'random_walk')
_TAG = 0xC0FFEE            # stream tag: independent of the sonar and acoustic draws
_BLOCK = 1024              # samples per generator block


@dataclass(frozen=True)
class CurrentConfig:
    """
    Configuration of the ocean current (SI; angles in rad).

    Attributes
    ----------
    model : {'constant', 'random_walk'}
    speed : float
        m/s, speed V (>= 0): the constant value, or the mean and initial value of the walk.
    direction : float
        rad, direction beta the water moves toward, counter-clockwise from map x; the
        constant value, or the mean and initial value of the walk.
    speed_sigma : float
        (m/s)/sqrt(s), diffusion coefficient of the speed (random walk).
    direction_sigma : float
        rad/sqrt(s), diffusion coefficient of the direction (random walk).
    speed_tau, direction_tau : float
        s, correlation times T (> 0, ``math.inf`` = no mean reversion).
    speed_limits : (float, float) or None
        m/s, ``(min, max)`` bounds of the walk's speed, containing ``speed``; None:
        ``(0, inf)`` (the speed never goes negative).
    direction_limits : (float, float) or None
        rad, ``(min, max)`` bounds of the walk's direction, containing ``direction`` and
        within ``direction +- pi``; None: unbounded.
    sample_interval : float
        s, sample interval h of the walk (> 0; MSS SIMremus100: 1 s).
    seed : int
        Seed of the walk's counter-based generator (>= 0).
    dt : float
        s, the run's step (``t_k = k dt``, > 0).

    """

    model: str = 'constant'
    speed: float = 0.0
    direction: float = 0.0
    speed_sigma: float = 0.0
    direction_sigma: float = 0.0
    speed_tau: float = 100.0
    direction_tau: float = 200.0
    speed_limits: tuple | None = None
    direction_limits: tuple | None = None
    sample_interval: float = 1.0
    seed: int = 0
    dt: float = 0.1

    def __post_init__(self) -> None:
        for name in ('speed_limits', 'direction_limits'):
            val = getattr(self, name)
            if val is not None:
                try:
                    object.__setattr__(self, name, tuple(val))
                except TypeError:
                    pass                               # reported by validate_current

    @property
    def still(self) -> bool:
        """Return True when there is no water motion at all (a constant current of speed 0)."""
        return self.model == 'constant' and self.speed == 0.0


def _number(name: str, v, lo: float | None = None, strict: bool = False,
            allow_inf: bool = False) -> None:
    ok = isinstance(v, Real) and not isinstance(v, bool) and not math.isnan(v)
    ok = ok and (allow_inf or math.isfinite(v))
    if ok and lo is not None:
        ok = v > lo if strict else v >= lo
    if not ok:
        bound = '' if lo is None else (f' > {lo:g}' if strict else f' >= {lo:g}')
        kind = 'a number' if allow_inf else 'a finite number'
        raise ValueError(f'current.{name}: expected {kind}{bound}, found {v!r}')


def validate_current(cfg: CurrentConfig) -> CurrentConfig:
    """
    Check a :class:`CurrentConfig`; raise a one-line ``ValueError`` naming the field.

    Returns
    -------
    CurrentConfig
        ``cfg`` itself.

    """
    if cfg.model not in MODELS:
        raise ValueError(f'current.model: expected one of {list(MODELS)}, found {cfg.model!r}')
    _number('speed', cfg.speed, 0.0)
    _number('direction', cfg.direction)
    _number('speed_sigma', cfg.speed_sigma, 0.0)
    _number('direction_sigma', cfg.direction_sigma, 0.0)
    _number('speed_tau', cfg.speed_tau, 0.0, strict=True, allow_inf=True)
    _number('direction_tau', cfg.direction_tau, 0.0, strict=True, allow_inf=True)
    _number('sample_interval', cfg.sample_interval, 0.0, strict=True)
    _number('dt', cfg.dt, 0.0, strict=True)
    if isinstance(cfg.seed, bool) or not isinstance(cfg.seed, Integral) or cfg.seed < 0:
        raise ValueError(f'current.seed: expected an integer >= 0, found {cfg.seed!r}')
    for name, mean, unit in (('speed_limits', cfg.speed, 'm/s'),
                             ('direction_limits', cfg.direction, 'rad')):
        lim = getattr(cfg, name)
        if lim is None:
            continue
        if (not isinstance(lim, tuple) or len(lim) != 2
                or not all(isinstance(v, Real) and not isinstance(v, bool)
                           and not math.isnan(v) for v in lim)):
            raise ValueError(f'current.{name}: expected (min, max) in {unit}, found {lim!r}')
        lo, hi = lim
        if not lo <= mean <= hi:
            what = 'speed' if name == 'speed_limits' else 'direction'
            raise ValueError(f'current.{name}: expected min <= {what} ({mean:g} {unit}) <= '
                             f'max, found ({lo:g}, {hi:g})')
    if cfg.speed_limits is not None and cfg.speed_limits[0] < 0.0:
        raise ValueError(f'current.speed_limits: expected min >= 0 m/s, found '
                         f'{cfg.speed_limits[0]:g}')
    if cfg.direction_limits is not None:
        lo, hi = cfg.direction_limits
        if lo < cfg.direction - math.pi or hi > cfg.direction + math.pi:
            raise ValueError(f'current.direction_limits: expected within direction +- pi '
                             f'({cfg.direction - math.pi:g}, {cfg.direction + math.pi:g}) '
                             f'rad, found ({lo:g}, {hi:g})')
    return cfg


class CurrentField:
    """
    The current of a run as a function of the step.

    Parameters
    ----------
    cfg : CurrentConfig
        Validated here.

    """

    def __init__(self, cfg: CurrentConfig) -> None:
        self.cfg = validate_current(cfg)
        c = cfg
        self._const = (c.speed * math.cos(c.direction), c.speed * math.sin(c.direction))
        if c.model == 'constant':
            return
        h = c.sample_interval
        self._mean = np.array([c.speed, c.direction])
        decay, var = [], []
        for tau in (c.speed_tau, c.direction_tau):
            if math.isinf(tau):                      # undamped: a random walk
                decay.append(1.0)
                var.append(h)
            else:
                decay.append(math.exp(-h / tau))
                var.append(-(tau / 2.0) * math.expm1(-2.0 * h / tau))
        self._decay = np.array(decay)
        self._std = np.array([c.speed_sigma, c.direction_sigma]) * np.sqrt(var)
        s_lo, s_hi = c.speed_limits if c.speed_limits is not None else (0.0, math.inf)
        d_lo, d_hi = (c.direction_limits if c.direction_limits is not None
                      else (-math.inf, math.inf))
        self._lo = np.array([s_lo, d_lo], float)
        self._hi = np.array([s_hi, d_hi], float)
        first = np.minimum(self._hi, np.maximum(self._lo, self._mean))
        self._samples = first[None, :].copy()          # (n, 2): speed, direction
        self._blocks: dict[int, np.ndarray] = {}

    # -- the random walk -------------------------------------------------------------------
    def _noise(self, j: int) -> np.ndarray:
        b = j // _BLOCK
        blk = self._blocks.get(b)
        if blk is None:
            blk = np.random.default_rng((self.cfg.seed, _TAG, b)).standard_normal((_BLOCK, 2))
            self._blocks = {b: blk}                    # samples are built in order: keep one
        return blk[j % _BLOCK]

    def _ensure(self, j: int) -> None:
        """Build samples 0 .. j (always in order from the last one built)."""
        n = len(self._samples)
        if j < n:
            return
        out = np.empty((j + 1, 2))
        out[:n] = self._samples
        x = out[n - 1].copy()
        for i in range(n, j + 1):
            x = self._mean + self._decay * (x - self._mean) + self._std * self._noise(i - 1)
            np.minimum(self._hi, np.maximum(self._lo, x), out=x)
            out[i] = x
        self._samples = out

    def speed_direction_at(self, k: int) -> tuple[float, float]:
        """``(V m/s, beta rad)`` of the current at step ``k`` (time ``k dt``)."""
        if isinstance(k, bool) or not isinstance(k, Integral) or k < 0:
            raise ValueError(f'CurrentField: step k: expected an integer >= 0, found {k!r}')
        c = self.cfg
        if c.model == 'constant':
            return float(c.speed), float(c.direction)
        pos = k * c.dt / c.sample_interval
        j = int(math.floor(pos + 16.0 * np.finfo(float).eps * max(1.0, pos)))
        frac = min(1.0, max(0.0, pos - j))
        self._ensure(j + 1)
        a, b = self._samples[j], self._samples[j + 1]
        val = a + frac * (b - a) if frac > 0.0 else a
        return float(val[0]), float(val[1])

    def current_at(self, k: int, t: float | None = None) -> tuple[float, float]:
        """
        ``(Vx, Vy)`` m/s in the map frame at step ``k``, held over ``[t_k, t_{k+1})``.

        Parameters
        ----------
        k : int
            Step index (>= 0).
        t : float, optional
            s, the step's time, for callers that hold it: it must be ``k dt`` (to 1e-6 s);
            the value depends on ``k`` only.

        Returns
        -------
        (float, float)
            ``V (cos beta, sin beta)``; ``(0.0, 0.0)`` for still water.

        """
        if t is not None and not abs(float(t) - k * self.cfg.dt) <= 1e-6:
            raise ValueError(f'CurrentField.current_at: t: expected k dt = '
                             f'{k * self.cfg.dt:.6f} s for k = {k}, found {t!r}')
        if self.cfg.model == 'constant':
            if isinstance(k, bool) or not isinstance(k, Integral) or k < 0:
                raise ValueError(f'CurrentField: step k: expected an integer >= 0, '
                                 f'found {k!r}')
            return self._const
        V, beta = self.speed_direction_at(k)
        return V * math.cos(beta), V * math.sin(beta)

    def history(self, n: int) -> np.ndarray:
        """``(n, 2)`` array of :meth:`current_at` for ``k = 0 .. n-1`` (m/s, map frame)."""
        return np.array([self.current_at(k) for k in range(int(n))], float).reshape(-1, 2)
