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
The graph's topics in one table (pure, no ROS): names, types, QoS, who writes and reads.

The nodes take their start-up consumers from it (a publisher is ready when the nodes
listed here have matched it), the sim clock its list of graph nodes, the recorder the
topics it must hold every step of, and docs/INTERFACES.md its topic table
(:func:`markdown_table`; a test checks that the document shows this table).

Names and nodes are templates: ``{i}`` is a vehicle index, ``{j}`` every *other* vehicle.
QoS kinds (:mod:`auv_common.ros.qos`): ``lockstep`` (reliable, volatile; keep-all writers,
deep readers), ``latched`` (reliable, transient local, depth 1), ``ready`` (the start-up
barrier), ``diag``, ``tf`` (reliable, volatile, depth 100: what tf2 listeners use).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ['Topic', 'TOPICS', 'PER_VEHICLE_NODES', 'expected_nodes', 'topic', 'consumers',
           'lockstep_topics', 'per_step_topics', 'is_per_step', 'markdown_table', 'producers',
           'SINGLETON_PRODUCERS']

PER_VEHICLE_NODES = ('dynamics_sim', 'lq_controller', 'formation_planner')
SHARED_NODES = ('/target_sim', '/acoustic_channel')
# producers that are never restarted during a run: a second publisher with their name on
# their topics is another graph on the same ROS domain (auv_common.core.trust)
SINGLETON_PRODUCERS = ('/sim_clock',)


@dataclass(frozen=True)
class Topic:
    """One topic of the graph (templates: ``{i}`` vehicle, ``{j}`` every other vehicle)."""

    key: str                    # short name the code uses
    name: str
    type: str                   # noqa: A003 - ``pkg/msg/Type``, a field name callers use
    qos: str
    producer: str
    consumers: tuple = ()       # graph nodes that must be matched before the run
    lockstep_consumers: tuple = ()   # further consumers in lockstep mode only
    per_step: bool = False      # one message per lockstep step
    note: str = ''


TOPICS: tuple[Topic, ...] = (
    Topic('clock', '/clock', 'rosgraph_msgs/msg/Clock', 'lockstep', '/sim_clock',
          ('every graph node',), per_step=True,
          note='t_k; lockstep: t_(k+1) after every /auvN/cmd of step k'),
    Topic('odom', '/auv{i}/odom', 'nav_msgs/msg/Odometry', 'lockstep', '/auv{i}/dynamics_sim',
          ('/auv{i}/lq_controller', '/auv{i}/formation_planner', '/target_sim',
           '/acoustic_channel'), ('/sim_clock',), per_step=True,
          note='state x_k: pose in map, twist (u, v, r) in auvN/base_link'),
    Topic('cmd', '/auv{i}/cmd', 'sensor_msgs/msg/JointState', 'lockstep',
          '/auv{i}/lq_controller', ('/auv{i}/dynamics_sim', '/sim_clock'), per_step=True,
          note='[propeller, rudder]: thrust N in effort[0], rudder rad in position[1]'),
    Topic('reference', '/auv{i}/reference', 'nav_msgs/msg/Odometry', 'lockstep',
          '/auv{i}/formation_planner', ('/auv{i}/lq_controller',), per_step=True,
          note='x_ref_k: desired X, Y, psi and u, v, r'),
    Topic('contacts', '/auv{i}/sonar/contacts', 'geometry_msgs/msg/PoseArray', 'lockstep',
          '/target_sim', ('/auv{i}/formation_planner',), per_step=True,
          note='contacts in auvN/base_link every ping; empty = no detection'),
    Topic('packet', '/acomms/auv{i}/state', 'auv_interfaces/msg/AcousticPacket', 'lockstep',
          '/auv{i}/formation_planner', ('/acoustic_channel',), per_step=True,
          note='the acoustic packet: sender, mode, lead, slot, state, target estimate; '
               'sent once, to the channel'),
    Topic('delivery', '/acomms/auv{i}/delivery', 'auv_interfaces/msg/AcousticDelivery',
          'lockstep', '/acoustic_channel', ('/auv{i}/formation_planner',), per_step=True,
          note='what auvN hears at t_k (packets of earlier steps, each with its stamp; '
               'possibly none): one per step'),
    Topic('target', '/target/odom', 'nav_msgs/msg/Odometry', 'lockstep', '/target_sim',
          per_step=True, note='ground truth, for analysis only'),
    Topic('current', '/ocean/current', 'geometry_msgs/msg/TwistStamped', 'lockstep',
          '/sim_clock', per_step=True,
          note='ocean current of step k (held over [t_k, t_k+1)): twist.linear = (Vx, Vy, 0) '
               'm/s in map; every dynamics node applies the same; for analysis'),
    Topic('mode', '/auv{i}/mode', 'std_msgs/msg/String', 'latched',
          '/auv{i}/formation_planner', note='search / track, on change'),
    Topic('gain', '/auv{i}/lq/gain', 'std_msgs/msg/Float64MultiArray', 'latched',
          '/auv{i}/lq_controller', note='K (2x6) on every (re)linearisation'),
    Topic('operating_point', '/auv{i}/lq/operating_point', 'std_msgs/msg/Float64MultiArray',
          'latched', '/auv{i}/lq_controller', note='the linearisation point of K'),
    Topic('tf', '/tf', 'tf2_msgs/msg/TFMessage', 'tf', '/auv{i}/dynamics_sim, /target_sim',
          note='map -> auvN/base_link every step, map -> target'),
    Topic('markers', '/auv{i}/formation/markers', 'visualization_msgs/msg/MarkerArray',
          'lockstep', '/auv{i}/formation_planner',
          note='the slot, the reference and the line to the lead, every viz_period steps'),
    Topic('ready', '/sim/ready', 'std_msgs/msg/String', 'ready', 'every graph node',
          ('/sim_clock',), note="start-up barrier: each node's name once it is matched"),
    Topic('status', '/sim/status', 'std_msgs/msg/String', 'latched', '/sim_clock',
          note='waiting / running / done: N steps ... / failed: ...'),
    Topic('alive', '/sim/alive', 'std_msgs/msg/String', 'latched', '/sim_clock',
          note='live set (JSON): vehicles declared down / back, by step'),
    Topic('diagnostics', '/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', 'diag',
          'every graph node', note='link counters, rejected inputs, gain warnings'),
)
_BY_KEY = {t.key: t for t in TOPICS}


def topic(key: str, i: int | None = None) -> str:
    """Return the topic name of ``key`` for vehicle ``i``."""
    return _BY_KEY[key].name.format(i=i)


def expected_nodes(n_vehicles: int, extra: tuple = ()) -> list[str]:
    """Fully qualified names of the graph nodes (every one reports on /sim/ready)."""
    names = [f'/auv{i}/{n}' for i in range(n_vehicles) for n in PER_VEHICLE_NODES]
    return names + list(SHARED_NODES) + [e for e in extra if e]


def consumers(key: str, i: int, n_vehicles: int = 0, lockstep: bool = True) -> list[str]:
    """Return the graph nodes reading topic ``key`` of vehicle ``i`` (matched before the run)."""
    t = _BY_KEY[key]
    names = list(t.consumers) + (list(t.lockstep_consumers) if lockstep else [])
    out = []
    for c in names:
        if '{j}' in c:
            out += [c.format(j=j) for j in range(n_vehicles) if j != i]
        else:
            out.append(c.format(i=i))
    return out


def _entry(name: str) -> tuple[Topic, int | None] | None:
    """Return the table's entry of the concrete topic ``name`` and its index, or None."""
    for t in TOPICS:
        if '{i}' not in t.name:
            if t.name == name:
                return t, None
            continue
        head, tail = t.name.split('{i}', 1)
        if name.startswith(head) and name.endswith(tail):
            idx = name[len(head):len(name) - len(tail)]
            if idx.isdigit() and str(int(idx)) == idx:
                return t, int(idx)
    return None


def producers(name: str) -> tuple[str, ...]:
    """
    Return the graph node(s) that publish the topic ``name`` (empty: none or many).

    ``/auv3/cmd`` -> ``('/auv3/lq_controller',)``, ``/clock`` -> ``('/sim_clock',)``;
    topics every node writes (``/diagnostics``, ``/sim/ready``) and names not in the table
    give ``()``.
    """
    found = _entry(name)
    if found is None:
        return ()
    t, i = found
    if t.producer.startswith('every') or ',' in t.producer:
        return ()
    return (t.producer if i is None else t.producer.format(i=i),)


def is_per_step(name: str) -> bool:
    """
    Whether the concrete topic ``name`` carries one message per lockstep step.

    ``/auv3/odom``, ``/target/odom`` -> True; ``/auv3/mode``, ``/tf``, a name not in the
    table -> False.  A reader outside the graph that must hold every step (the recorder)
    reads exactly these (:func:`per_step_topics`).
    """
    found = _entry(name)
    return found is not None and found[0].per_step


def readers_to_wait_for(name: str, count: int, consumers, observers,
                        wait_for_consumers: bool = True) -> tuple[int, tuple[str, ...]]:
    """
    Give what a publisher of ``name`` waits for before it is ready: (readers, names).

    ``consumers`` are the graph nodes that read ``name``; ``observers`` the readers outside
    the graph that hold every step (the recorder, a test probe), waited for only on a
    per-step topic (:func:`is_per_step`), each on top of a bare ``count``.  With
    ``wait_for_consumers`` false (a node run on its own) neither is waited for: one matched
    reader of any name if there were consumers, else ``count``.  ``readers`` is at least
    the number of names.
    """
    consumers, count = tuple(consumers), int(count)
    if not wait_for_consumers:
        return (max(count, 1) if consumers else count), ()
    added = tuple(o for o in observers or () if o and o not in consumers)
    if added and is_per_step(name):
        consumers += added
        if count > 0:                   # a count of readers: the observers' on top
            count += len(added)
    return max(count, len(consumers)), consumers


def _names(n_vehicles: int, keep) -> list[str]:
    out = []
    for t in TOPICS:
        if not keep(t):
            continue
        if '{i}' in t.name:
            out += [t.name.format(i=i) for i in range(n_vehicles)]
        else:
            out.append(t.name)
    return out


def per_step_topics(n_vehicles: int) -> list[str]:
    """Topics with one message per lockstep step (a complete bag holds every step)."""
    return _names(n_vehicles, lambda t: t.per_step)


def lockstep_topics(n_vehicles: int) -> list[str]:
    """Topics the recorder must have matched before the clock may publish t_0."""
    return _names(n_vehicles, lambda t: t.per_step or t.key == 'mode')


def markdown_table() -> str:
    """Return the topic table of docs/INTERFACES.md."""
    rows = ['| topic | type | QoS | from | to | per step | notes |',
            '|---|---|---|---|---|---|---|']
    for t in TOPICS:
        to = ', '.join(list(t.consumers) + [f'{c} (lockstep)' for c in t.lockstep_consumers])
        rows.append(f'| `{t.name}` | {t.type} | {t.qos} | {t.producer} | {to or "(tools)"} '
                    f'| {"yes" if t.per_step else ""} | {t.note} |')
    return '\n'.join(rows)


if __name__ == '__main__':
    print(markdown_table())
