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
Parameters of the acoustic channel node: specs and builder (pure, no ROS).

``/acoustic_channel`` flat dict (:data:`SPECS`) -> :class:`~auv_acomms.channel.ChannelConfig`
(:func:`build`); the same config serves every receiver (one
:class:`~auv_acomms.channel.AcousticChannel` each).  ``enabled`` false = perfect links;
``max_range`` 0 = unlimited; ``max_bytes`` 0 = unlimited; ``bit_rate`` 0 = frames take no
time; ``tdma_slot`` 0 = no TDMA.  The scenario's ``acomms`` section becomes these
parameters, key for key (``auv_bringup.graph_params``).
"""

from __future__ import annotations

import math

from auv_common.core.params_spec import ParamSpec, TIME_SPECS, validate_flat

SPECS = [
    *TIME_SPECS,
    ParamSpec('n_vehicles', None, 'vehicles /auv0 .. /auv{n-1} that send and receive',
              type='integer', min=1, max=999),
    ParamSpec('seed', 0, 'scenario seed (loss and jitter draws)', min=0),
    ParamSpec('enabled', False, 'the channel model on every link (false = perfect links: '
              'every packet heard at the next step)'),
    ParamSpec('sound_speed', 1500.0, 'speed of sound (propagation delay)', 'm/s', min=1e-3),
    ParamSpec('modem_latency', 0.0, 'fixed modem latency added to the delay', 's', min=0.0),
    ParamSpec('max_range', 0.0, 'maximum link range (0 = unlimited)', 'm', min=0.0),
    ParamSpec('loss_prob', 0.0, 'packet loss probability at zero range', min=0.0, max=1.0),
    ParamSpec('loss_range_exponent', 0.0, 'loss rising with range, p = p0 + (1 - p0) '
              '(r / max_range)^e (0 = constant)', min=0.0),
    ParamSpec('min_interval', 0.0, "minimum interval between one sender's transmissions "
              '(modem rate; 0 = every step)', 's', min=0.0),
    ParamSpec('max_bytes', 0, 'size limit of one transmission (0 = unlimited)', 'byte',
              min=0),
    ParamSpec('oversize', 'truncate', 'a packet over the size limit: truncate (state only) '
              'or drop', choices=('truncate', 'drop')),
    ParamSpec('bit_rate', 0.0, 'modem bit rate: a frame lasts 8 size / bit_rate (0 = no '
              'time)', 'bit/s', min=0.0),
    ParamSpec('half_duplex', False, 'half-duplex medium: deaf while transmitting, packets '
              'overlapping at a receiver collide (needs bit_rate > 0)'),
    ParamSpec('tx_jitter', 0.0, 'uniform random delay of each transmission start', 's',
              min=0.0),
    ParamSpec('tdma_slot', 0.0, 'TDMA slot per vehicle, in index order (0 = no TDMA)', 's',
              min=0.0),
    ParamSpec('tdma_guard', 0.0, 'silent end of each TDMA slot', 's', min=0.0),
]


def build(flat: dict, source: str = 'acoustic_channel'):
    """
    Flat dict -> :class:`~auv_acomms.channel.ChannelConfig` (validated).

    Raises
    ------
    ValueError
        One line naming the parameter.

    """
    from auv_acomms.channel import ChannelConfig, validate_channel
    v = validate_flat(SPECS, flat, source)
    try:
        cfg = ChannelConfig(
            enabled=v['enabled'], sound_speed=v['sound_speed'],
            modem_latency=v['modem_latency'],
            max_range=v['max_range'] if v['max_range'] > 0.0 else math.inf,
            loss_prob=v['loss_prob'], loss_range_exponent=v['loss_range_exponent'],
            min_interval=v['min_interval'], max_bytes=v['max_bytes'],
            oversize=v['oversize'], seed=v['seed'], dt=v['dt'], bit_rate=v['bit_rate'],
            half_duplex=v['half_duplex'], tx_jitter=v['tx_jitter'],
            tdma_slot=v['tdma_slot'], tdma_guard=v['tdma_guard'],
            n_vehicles=v['n_vehicles'])
        validate_channel(cfg)
    except ValueError as exc:
        raise ValueError(f'{source}: {exc}') from None
    return cfg
