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
Scenarios 1-3 on the fossen plant (monolithic runner), in still water and in a current.

In still water and in a 0.3 m/s current across the target's (final) track, the formation
switches to track and sits on the target's track at L and +-W, in the target's frame
(README "A REMUS 100 in a current").

The bounds are those of the README table with a margin; ILOS is what holds the formation
in the current (the look-ahead law alone leaves a standing offset), and the thesis's
controller on this plant fails -- cleanly.
"""

import math

from auv_analysis.inputs import load_run_folder
from auv_analysis.metrics import compute_metrics
from auv_bringup import runner
from auv_bringup.scenario import _merge, cli_overrides, load_scenario
import numpy as np
import pytest

L, W = 15.0, 10.0
# across the target's final track (60, 90, 0 deg), the water moving to its port side
ACROSS = {'scenario1': '0.3,150', 'scenario2': '0.3,180', 'scenario3': '0.3,90'}
CASES = [(name, cur) for name in ACROSS for cur in (None, ACROSS[name])]


@pytest.fixture(scope='module', params=CASES, ids=[f'{n}-{"current" if c else "still"}'
                                                   for n, c in CASES])
def run(request):
    name, cur = request.param
    r = runner.run(load_scenario(name, overrides=cli_overrides(plant='fossen', current=cur)))
    return name, cur, r, compute_metrics(r.histories)


def test_formation_switches_and_sits_on_the_target_track(run):
    name, cur, r, m = run
    assert m['all_tracking_at_end'] and 10.0 < m['mode_switch_time_s'] < 16.0
    lead = m['target_frame']['lead']
    assert abs(lead['along_error_steady_m']) < 0.02, lead
    assert abs(lead['cross_offset_steady_m']) < 0.03, lead
    v = {d['index']: d for d in m['target_frame']['vehicles']}
    assert v[1]['slot_m'] == [0.0, W] and v[2]['slot_m'] == [0.0, -W]
    for i in (1, 2):
        assert abs(v[i]['along_error_steady_m']) < 0.03, v[i]
        assert abs(v[i]['cross_error_steady_m']) < 0.06, v[i]
        assert v[i]['cross_error_max_steady_m'] < 0.15, v[i]
        assert v[i]['settling_time_s'] < 130.0, v[i]
    for s in m['spacing'].values():
        assert abs(s['steady_error_m']) < 0.1


def test_rudder_does_not_chatter_and_the_speed_through_water_is_rated(run):
    name, cur, r, m = run
    assert max(v['rudder_sat_flips'] for v in m['vehicles']) <= 6
    h = r.histories
    u_c = h.current[:, None, 0] * np.cos(h.x[:, :, 5]) + h.current[:, None, 1] * np.sin(
        h.x[:, :, 5])
    assert np.max(h.x[:, :, 0] - u_c) <= 2.56          # 2.554 m/s at full rpm through water
    assert np.all(h.x_ref[:, :, 0] <= 2.5 + 1e-12)       # the rated speed of the fossen file


def test_the_current_is_recorded(run, tmp_path):
    name, cur, r, m = run
    h = r.histories
    if cur is None:
        assert np.all(h.current == 0.0) and 'current' not in m
        return
    speed, direction = (float(v) for v in cur.split(','))
    want = speed * np.array([math.cos(math.radians(direction)),
                             math.sin(math.radians(direction))])
    assert np.allclose(h.current, want, rtol=0, atol=1e-15)
    assert m['current']['speed_mean_mps'] == pytest.approx(speed)
    assert m['current']['direction_mean_deg'] == pytest.approx(direction - 360 * (
        direction > 180))
    if name == 'scenario1':
        runner.save(r, tmp_path)
        back = load_run_folder(tmp_path).histories
        assert np.array_equal(back.current, h.current)
        assert back.thrust_max == h.thrust_max and back.rudder_max == h.rudder_max
        from auv_analysis.plots import figure_xy
        texts = [t.get_text() for t in figure_xy(back, m).axes[0].texts]
        assert 'current 0.30 m/s' in texts                 # the arrow's label


def test_without_ilos_a_cross_current_leaves_a_standing_offset():
    """
    Scenario 1, 0.3 m/s across the track toward its starboard side (-30 deg).

    With the look-ahead law alone (no integral) the formation sits 0.4-0.5 m beside its
    slots (the LQ gain's own crab compensation, K_psi / K_v ~ u, is not exact); ILOS:
    under 3 cm.
    """
    worst = {}
    for law in ('lookahead', 'ilos'):
        over = _merge(cli_overrides(plant='fossen', current='0.3,-30'),
                      {'formation': {'guidance': law}})
        m = compute_metrics(runner.run(load_scenario('scenario1', overrides=over)).histories)
        worst[law] = max(abs(v['cross_error_steady_m']) for v in m['target_frame']['vehicles'])
    assert worst['lookahead'] > 0.3 and worst['ilos'] < 0.03, worst


def test_the_thesis_controller_fails_on_the_fossen_plant_and_the_run_ends_cleanly():
    """
    The printed gain with the seed law (and the thesis's guidance) on the fossen plant.

    Positive rudder turns the other way, the heading loop is positive feedback; the rudder
    sits at its limit and the formation never forms -- but the run completes.
    """
    base = load_scenario('scenario1', duration=60.0).data
    over = {'vehicle': {'profile': 'fossen'}, 'controller': dict(base['controller']),
            'formation': {k: base['formation'][k] for k in ('lookahead', 'guidance')}}
    r = runner.run(load_scenario('scenario1', duration=60.0, overrides=over))
    m = compute_metrics(r.histories)
    assert np.all(np.isfinite(r.histories.x))
    assert min(v['saturated_fraction'] for v in m['vehicles']) > 0.5
    assert m['lead_range_final_m'] > 100.0


def test_still_water_runs_are_todays_runs():
    """
    A still current (speed 0, any direction) gives the histories of no current section.

    A scenario with an explicit still current and the same scenario without a current
    section give the same histories, bit for bit.
    """
    base = runner.run(load_scenario('scenario1', duration=20.0)).histories
    still = runner.run(load_scenario('scenario1', duration=20.0, overrides=cli_overrides(
        current='0,45'))).histories
    assert still.x.tobytes() == base.x.tobytes() and still.tau.tobytes() == base.tau.tobytes()
    assert np.all(base.current == 0.0)
