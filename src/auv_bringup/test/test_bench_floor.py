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
