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

"""The no-math floor of ``make bench`` as real processes over real DDS (never its speed)."""

import os

from auv_bringup import bench_floor
from auv_common.testing.proc import ros_env, unique_domain_id


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_floor_runs_two_vehicles_in_lockstep_and_reaps_them(tmp_path):
    pids = []
    r = bench_floor.run_floor(2, 300, out=tmp_path, env=ros_env(unique_domain_id()),
                              timeout=60.0, on_start=pids.extend)
    assert r['processes'] == len(pids) == 8          # 3 per vehicle, clock, target
    assert r['steps'] == 300 and r['run_s'] > 0 and r['ready_s'] is not None
    assert r['wall_s'] >= r['ready_s']
    clock = (tmp_path / 'sim_clock.log').read_text()
    assert 'all 8 nodes ready' in clock and '[floor_clock] DONE 300 steps' in clock
    assert not [p for p in pids if _alive(p)]
    logs = {p.name for p in tmp_path.iterdir()}
    assert {'auv1_formation_planner.log', 'target_sim.log'} <= logs
    assert not [n for n in logs if 'Traceback' in (tmp_path / n).read_text()]
