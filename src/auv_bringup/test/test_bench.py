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

"""The arithmetic of ``make bench`` (pure: no DDS, no processes)."""

from auv_bringup import bench
from auv_bringup import bench_floor
from auv_common.core.codecs import raw_step
import pytest


def test_marginal_rtf_is_the_rate_of_the_extra_steps():
    # 200 more steps of 0.05 s in 4 more seconds: 10 sim s / 4 wall s
    assert bench.marginal_rtf(100, 2.0, 300, 6.0, 0.05) == pytest.approx(2.5)
    # a constant start-up cost added to both runs cancels
    assert bench.marginal_rtf(100, 2.0 + 7.0, 300, 6.0 + 7.0, 0.05) == pytest.approx(2.5)


@pytest.mark.parametrize('args, word', [((300, 1.0, 100, 2.0, 0.05), 'more steps'),
                                        ((100, 1.0, 100, 2.0, 0.05), 'more steps'),
                                        ((100, 3.0, 300, 2.0, 0.05), 'did not take longer')])
def test_marginal_rtf_refuses_what_has_no_rate(args, word):
    with pytest.raises(ValueError, match=word):
        bench.marginal_rtf(*args)


def test_ratio_and_its_format():
    assert bench.ratio(3.0, 2.0) == 1.5
    assert bench.ratio(None, 2.0) is None
    assert bench.ratio(1.0, None) is None
    assert bench.ratio(1.0, 0.0) is None
    assert bench.fmt_ratio(1.523) == '1.52x'
    assert bench.fmt_ratio(12.0, 1) == '12.0x'
    assert bench.fmt_ratio(None) == 'n/a'
    assert bench.fmt(None) == '–'
    assert bench.fmt(2.345, 2) == '2.35'


def test_steps_table():
    table = bench.parse_steps(['3:300:900', '30:100:300'])
    assert table == {3: (300, 900), 30: (100, 300)}
    assert bench.steps_for(3, table) == (300, 900)
    assert bench.steps_for(9, table) == (300, 900)       # nearest count
    assert bench.steps_for(25, table) == (100, 300)
    for bad in ('3:300', '3:900:300', 'x:1:2', '0:1:2'):
        with pytest.raises(ValueError, match='--steps'):
            bench.parse_steps([bad])


def test_single_run_spec():
    got = bench.parse_single_run(['process:30', 'single:9'])
    assert got == {('process', 30), ('single', 9)}
    for bad in ('proc:30', 'process', 'process:x'):
        with pytest.raises(ValueError, match='--single-run'):
            bench.parse_single_run([bad])


def test_deliveries_and_processes():
    # the channel node: one delivery per planner; the old topology: N - 1 packets each
    for n in (3, 9, 30):
        assert bench.deliveries_per_step(n) == n
        plan = bench_floor.floor_plan(n)
        assert bench_floor.packet_deliveries(plan) == n * (n - 1)
        assert len(plan) == 3 * n + 2               # no channel node in the old graph
    assert bench.processes_of('process', 30) == 93
    assert bench.processes_of('vehicle', 9) == 12
    assert bench.processes_of('single', 30) == 1


def test_floor_plan_wiring():
    plan = bench_floor.floor_plan(3)
    readers = bench_floor.readers(plan)
    assert readers['/clock'] == 3 * 3 + 1           # every node but the clock
    assert readers['/acomms/auv0/state'] == 2       # the other planners
    assert readers['/auv1/odom'] == 4               # controller, planner, target, clock
    assert '/tf' not in readers and '/ocean/current' not in readers
    planner = bench_floor.role_of(plan, 'planner', 1)
    assert ('/acomms/auv1/state', 1) not in planner.inputs
    assert ('/acomms/auv2/state', 1) in planner.inputs
    assert ('/auv1/sonar/contacts', 0) in planner.inputs
    produced = {t for r in plan for t in r.outputs}
    assert all(t in produced for t in readers)      # every input has a producer
    with pytest.raises(ValueError, match='role'):
        bench_floor.role_of(plan, 'planner', 3)
    with pytest.raises(ValueError, match='--vehicles'):
        bench_floor.floor_plan(0)


def test_stamp_gives_the_step_back():
    template = bytes(40)
    dt_ns = 50_000_000
    for k in (0, 1, 19, 20, 12345):
        assert raw_step(bench_floor.stamp(template, k, dt_ns), dt_ns) == k


def _fake(runs):
    it = iter(runs)
    return lambda steps: next(it)


def test_measure_marginal_and_one_run():
    ok1 = {'status': 'ok', 'run_s': 2.0, 'ready_s': 5.0, 'peak_rss_MiB': 80.0,
           'rss_processes': 6}
    ok2 = {'status': 'ok', 'run_s': 6.0, 'ready_s': 6.0, 'peak_rss_MiB': 90.0,
           'rss_processes': 6}
    row = bench.measure(_fake([ok1, ok2]), 3, (100, 300), 0.05, once=False)
    assert row['status'] == 'ok' and row['method'] == 'marginal'
    assert row['real_time_factor'] == pytest.approx(2.5)
    assert row['ms_per_step'] == pytest.approx(20.0)
    assert row['ready_s'] == 6.0 and row['peak_rss_MiB'] == 90.0
    row = bench.measure(_fake([ok2]), 3, (100, 300), 0.05, once=True)
    assert row['method'] == 'one run' and len(row['runs']) == 1
    assert row['real_time_factor'] == pytest.approx(300 * 0.05 / 6.0)


def test_cpu_and_context_switches_per_step_are_marginal_too():
    ok1 = {'status': 'ok', 'run_s': 2.0, 'ready_s': 5.0, 'peak_rss_MiB': 80.0,
           'rss_processes': 6, 'cpu_s': 10.0, 'switches': 5000}
    ok2 = {'status': 'ok', 'run_s': 6.0, 'ready_s': 6.0, 'peak_rss_MiB': 90.0,
           'rss_processes': 6, 'cpu_s': 16.0, 'switches': 45000}
    row = bench.measure(_fake([ok1, ok2]), 3, (100, 300), 0.05, once=False)
    assert row['cpu_ms_per_step'] == pytest.approx(30.0)       # 6 s over 200 steps
    assert row['switches_per_step'] == pytest.approx(200.0)
    row = bench.measure(_fake([ok2]), 3, (100, 300), 0.05, once=True)
    assert row['cpu_ms_per_step'] == pytest.approx(16e3 / 300)


def test_counters_read_every_thread_of_a_real_process():
    import os
    import threading
    import time
    stop = threading.Event()

    def busy():                                         # CPU in a second thread
        while not stop.is_set():
            sum(range(10_000))

    t = threading.Thread(target=busy)
    t.start()
    try:
        cpu0, sw0 = bench._counters(os.getpid())
        for _ in range(30):
            time.sleep(0.01)                            # switches of this thread
        cpu1, sw1 = bench._counters(os.getpid())
    finally:
        stop.set()
        t.join()
    assert cpu1 > cpu0 and sw1 >= sw0 + 30
    assert bench._counters(2 ** 22 + 12345) is None    # no such process


def test_measure_reports_a_refusal_without_a_second_run():
    refused = {'status': 'refused', 'why': '30 vehicles: too many'}
    row = bench.measure(_fake([refused]), 30, (100, 300), 0.05, once=False)
    assert row['status'] == 'refused' and row['why'] == '30 vehicles: too many'
    assert 'real_time_factor' not in row and len(row['runs']) == 1


def test_cost_ratios_and_table(capsys):
    def row(lay, n, ms, status='ok'):
        r = {'layout': lay, 'vehicles': n, 'status': status, 'processes': 1,
             'deliveries_per_step': n, 'method': 'marginal'}
        if status == 'ok':
            r.update(ms_per_step=ms, real_time_factor=50.0 / ms, ready_s=1.0,
                     peak_rss_MiB=100.0)
        else:
            r['why'] = 'no room'
        return r
    graph = [row('vehicle', 3, 10.0), row('vehicle', 30, 130.0), row('single', 3, 5.0),
             row('process', 3, 12.0), row('process', 30, None, 'refused')]
    c = bench.cost_ratios(graph, 3, 30)
    assert c == {'process': None, 'single': None, 'vehicle': pytest.approx(13.0)}
    res = {'dt_s': 0.05, 'scenario': 'scenario1', 'graph': graph,
           'floor': [row('floor', 3, 4.0)],
           'runner': {'vehicles': 3, 'real_time_factor': 30.0, 'ms_per_step': 1.7},
           'ratios': {'vehicle_vs_floor_9': None, 'cost_30_vs_3': c},
           'targets': {'vehicle_vs_floor_9': 1.5, 'cost_30_vs_3': 12.0},
           'bench_wall_s': 1.0, 'machine_before': {'loadavg_1_5_15': [1, 1, 1], 'cores': 2},
           'machine_after': {'loadavg_1_5_15': [1, 1, 1]}}
    bench.print_table(res, 3, 30)
    out = capsys.readouterr().out
    assert '| node graph, process layout, 30 vehicles | 1 | refused: no room |' in out
    assert 'vehicle layout, 30 vehicles | 1 | 1.0 | 0.38 | 130.00 | 13.00x |' in out
    assert 'vehicle layout: 13.00x (target <= 12x: missed)' in out


def test_sweep_only_measures_nothing(tmp_path):
    out = tmp_path / 'graph.json'
    assert bench.main(['--sweep-only', '--out', str(out)]) == 0
    assert not out.exists()


def test_a_run_that_only_failed_to_stop_keeps_its_rate_and_says_so():
    out = ('run_formation: process auv26 (/auv26/dynamics_sim, /auv26/lq_controller) was '
           'killed by SIGKILL: [INFO] ...\nrun_formation: node auv2_dynamics_sim was killed '
           'by SIGKILL: \n')
    assert bench.stop_problem(out) == 'SIGKILL at the stop: auv26, auv2_dynamics_sim'
    assert bench.stop_problem('run_formation: output in x (exit 0)') is None
    hung = ('run_formation: warning: the DDS teardown of node target_sim, process auv3 '
            '(/auv3/dynamics_sim, /auv3/lq_controller) did not finish after the run was done '
            '(a Fast DDS endpoint-destruction deadlock, or a very slow stop) and ...\n')
    assert bench.stop_problem(hung) == ('DDS teardown hung at the stop: node target_sim, '
                                        'process auv3 (/auv3/dynamics_sim, /auv3/lq_controller)')
    assert bench.stop_problem(out + hung).startswith('SIGKILL at the stop: auv26, ')
    many = ('run_formation: 31 processes did not exit cleanly: auv0_formation_planner (killed '
            'by SIGTERM), auv1_formation_planner (killed by SIGTERM), ...\n')
    assert bench.stop_problem(many) == '31 processes did not exit cleanly at the stop'
    assert bench.stop_problem('run_formation: node auv1_lq_controller was killed by SIGTERM: '
                              '\n') == 'SIGTERM at the stop: auv1_lq_controller'
    # more than the stop went wrong: not a stop problem, the run failed
    assert bench.stop_problem('run_formation: FAILED: node auv1_lq_controller exited\n'
                              + hung) is None
    ok1 = {'status': 'ok', 'run_s': 2.0, 'ready_s': 5.0, 'peak_rss_MiB': 80.0,
           'rss_processes': 6, 'stop': None}
    ok2 = dict(ok1, run_s=6.0, stop='SIGKILL at the stop: auv26')
    row = bench.measure(_fake([ok1, ok2]), 30, (100, 300), 0.05, once=False)
    assert row['status'] == 'ok' and row['stop'] == 'SIGKILL at the stop: auv26'
