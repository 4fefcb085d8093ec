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

"""The chapter-6 figure set (auv_analysis.plots): every figure built, labelled, saved."""

from auv_analysis import plots
from auv_analysis.metrics import compute_metrics
from auv_bringup import runner       # the reference histories (test only: bringup is above)
from auv_bringup.scenario import load_scenario
import matplotlib
from matplotlib.figure import Figure
import matplotlib.image as mpimg
import numpy as np
from numpy.testing import assert_allclose
import pytest

matplotlib.use('Agg')

BASE = ['xy', 'xy_transition', 'states', 'controls', 'range_error', 'tracking_range',
        'spacing', 'formation_errors']


@pytest.fixture(scope='module')
def run1():
    r = runner.run(load_scenario('scenario1', duration=40.0))
    return r.histories, compute_metrics(r.histories)


@pytest.fixture(scope='module')
def figs1(run1):
    h, m = run1
    return plots.build_figures(h, m, 'scenario1')


@pytest.fixture(scope='module')
def run3():
    """Scenario 3 up to just after the target's turn (70 s to 100 s)."""
    r = runner.run(load_scenario('scenario3', duration=110.0))
    return r.histories, compute_metrics(r.histories)


def _texts(fig: Figure) -> list[str]:
    return [t.get_text() for t in fig.findobj(matplotlib.text.Text)]


def _legend_labels(fig: Figure) -> list[str]:
    labels = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    for ax in fig.axes:
        if ax.get_legend() is not None:
            labels += [t.get_text() for t in ax.get_legend().get_texts()]
    return labels


def test_build_figures_gives_the_chapter6_set(figs1):
    assert list(figs1) == BASE, 'constant-heading target: no turn zoom'
    for name, fig in figs1.items():
        assert isinstance(fig, Figure)
        assert fig.get_suptitle().startswith('scenario1: '), name
        assert 6.0 <= fig.get_figwidth() <= 14.0 and 5.0 <= fig.get_figheight() <= 11.0


@pytest.mark.parametrize('name', BASE)
def test_every_axes_is_labelled_with_units(figs1, name):
    fig = figs1[name]
    for ax in fig.axes:
        assert ax.get_title(), (name, 'axes title')
        assert ax.get_ylabel().endswith(')'), (name, ax.get_ylabel(), 'unit in ylabel')
        if ax.get_xlabel():
            assert ax.get_xlabel().endswith(')'), (name, ax.get_xlabel())
        assert any(gl.get_visible() for gl in ax.get_xgridlines()), (name, 'grid')
    # the bottom axes of a column names its x quantity
    assert any(ax.get_xlabel() in ('time (s)', 'X (m)') for ax in fig.axes)
    assert _legend_labels(fig), (name, 'legend')


def test_xy_plot_equal_axes_tracks_and_snapshots(run1, figs1):
    h, m = run1
    for name in ('xy', 'xy_transition'):
        (ax,) = figs1[name].axes
        assert ax.get_aspect() == 1.0, name
        assert (ax.get_xlabel(), ax.get_ylabel()) == ('X (m)', 'Y (m)')
        labels = _legend_labels(figs1[name])
        assert {'target', 'auv0 (lead)', 'auv1', 'auv2'} <= set(labels)
        assert any(lb.startswith('formation at mode switch') for lb in labels)
    ax = figs1['xy'].axes[0]
    # every vehicle's whole track is drawn
    tracks = {ln.get_label(): ln for ln in ax.get_lines()}
    assert_allclose(tracks['auv1'].get_xdata(), h.x[:, 1, 3])
    assert_allclose(tracks['target'].get_ydata(), h.target[:, 1])
    # snapshots at 0, 20, 40 s and at the switch: one polyline per instant through the
    # vehicles in formation order (by track-slot cross offset: auv2, auv0, auv1)
    order = np.argsort(h.track_slots[:, 1], kind='stable')
    snaps = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == h.n_vehicles]
    k_sw = int(np.argmin(np.abs(h.t - m['mode_switch_time_s'])))
    wanted = [int(np.argmin(np.abs(h.t - s))) for s in (0.0, 20.0)] + [k_sw]
    for k in wanted:
        assert any(np.allclose(ln.get_xdata(), h.x[k, order, 3]) for ln in snaps), k
    xlim, ylim = ax.get_xlim(), ax.get_ylim()
    assert xlim[0] < h.x[:, :, 3].min() and xlim[1] > h.x[:, :, 3].max()
    assert ylim[0] < h.target[:, 1].min() and ylim[1] > h.target[:, 1].max()


def test_transition_zoom_window(run1, figs1):
    h, m = run1
    ax = figs1['xy_transition'].axes[0]
    t_sw = m['mode_switch_time_s']
    assert f'({t_sw:.1f} s)' in figs1['xy_transition'].get_suptitle()
    sel = (h.t >= t_sw - plots.ZOOM_BEFORE) & (h.t <= t_sw + plots.ZOOM_AFTER)
    y = h.x[sel, :, 4]
    assert ax.get_ylim()[0] <= y.min() and ax.get_ylim()[1] >= y.max()


def test_time_plots_mark_the_mode_switch(run1, figs1):
    h, m = run1
    t_sw = m['mode_switch_time_s']
    for name in BASE[2:]:
        for ax in figs1[name].axes:
            vlines = [ln for ln in ax.get_lines()
                      if len(ln.get_xdata()) == 2 and np.allclose(ln.get_xdata(), t_sw)]
            assert vlines, (name, ax.get_title())
        assert f'mode switch ({t_sw:.1f} s)' in _legend_labels(figs1[name])


def test_states_in_degrees_and_controls_with_limits(run1, figs1):
    h, _ = run1
    ax_u, ax_v, ax_r, ax_psi = figs1['states'].axes
    assert [a.get_ylabel() for a in (ax_u, ax_v, ax_r, ax_psi)] == [
        'u (m/s)', 'v (m/s)', 'r (deg/s)', 'psi (deg)']
    psi = {ln.get_label(): ln.get_ydata() for ln in ax_psi.get_lines()}
    assert_allclose(psi['auv0 (lead)'], np.degrees(np.unwrap(h.x[:, 0, 5])))
    assert_allclose(psi['auv0 (lead)'][0], 90.0)
    ax_t, ax_rud = figs1['controls'].axes
    assert (ax_t.get_ylabel(), ax_rud.get_ylabel()) == ('thrust (N)', 'rudder (deg)')
    hlines_t = {round(float(ln.get_ydata()[0]), 3) for ln in ax_t.get_lines()
                if len(ln.get_ydata()) == 2}
    hlines_r = {round(float(ln.get_ydata()[0]), 3) for ln in ax_rud.get_lines()
                if len(ln.get_ydata()) == 2}
    assert 19.845 in hlines_t
    assert {15.0, -15.0} <= hlines_r
    rud = [ln for ln in ax_rud.get_lines() if ln.get_label() == 'auv0 (lead)'
           or len(ln.get_ydata()) == len(h.t)][0]
    assert_allclose(rud.get_ydata(), np.degrees(h.tau[:, 0, 1]))
    assert 'thrust limit 19.845 N' in _legend_labels(figs1['controls'])


def test_range_plots_show_the_metrics_quantities(run1, figs1):
    h, m = run1
    d = plots.derived(h)
    assert_allclose(d['lead_range'][-1], m['lead_range_final_m'])
    for v in m['vehicles']:
        assert_allclose(d['range_error'][-1, v['index']], v['range_error_final_m'])
    for key, s in m['spacing'].items():
        a, b = (int(x) for x in key.split('-'))
        assert_allclose(d['spacing'][(a, b)][-1], s['final_m'])
    ax_all, _ = figs1['tracking_range'].axes
    assert any(np.allclose(ln.get_ydata(), h.L) for ln in ax_all.get_lines()
               if len(ln.get_ydata()) == 2)
    assert 'L = 15 m' in _legend_labels(figs1['tracking_range'])
    assert 'W = 10 m' in _legend_labels(figs1['spacing'])
    assert {'auv2 - auv0', 'auv0 - auv1'} <= set(_legend_labels(figs1['spacing']))


def test_write_figures_writes_valid_pngs(run1, tmp_path):
    h, m = run1
    paths = plots.write_figures(h, m, tmp_path / 'fig', 'scenario1')
    assert [p.name for p in paths] == [f'{n}.png' for n in BASE]
    for p in paths:
        assert p.is_file() and p.stat().st_size > 10_000, p
        img = mpimg.imread(p)
        assert img.ndim == 3 and img.shape[2] in (3, 4), p
        assert img.shape[0] >= 500 and img.shape[1] >= 600, (p, img.shape)
        # not blank: a good share of non-white pixels
        assert np.mean(img[..., :3] < 0.9) > 0.01, p


def test_turn_zoom_when_the_target_turns(run3):
    h, m = run3
    turns = plots.target_turns(h)
    assert len(turns) == 1
    assert_allclose(turns[0], (70.0, 100.0), atol=0.25)   # 90 deg at 3 deg/s from 70 s
    figs = plots.build_figures(h, m, 'scenario3')
    assert 'xy_turn' in figs
    assert 'heading change (70 s to 100 s)' in figs['xy_turn'].get_suptitle()
    # the turn is shaded on the time plots
    assert 'target turning' in _legend_labels(figs['states'])


def test_single_vehicle_and_too_short():
    r = runner.run(load_scenario('scenario1', n_vehicles=1, duration=12.0))
    h = r.histories
    figs = plots.build_figures(h, compute_metrics(h), 'one')
    assert list(figs) == BASE
    assert 'one vehicle: no neighbours' in [t.get_text() for t in figs['spacing'].axes[0].texts]
    short = runner.run(load_scenario('scenario1', n_vehicles=1, duration=0.05)).histories
    with pytest.raises(ValueError, match='at least 2 steps'):
        plots.build_figures(short, None, 'short')


def test_formation_errors_figure_shows_the_target_frame_errors(figs1, run1):
    h, m = run1
    fig = figs1['formation_errors']
    ax_a, ax_c = fig.axes[:2]
    assert 'along-track error (m, symlog)' == ax_a.get_ylabel()
    assert 'cross-track error (m, symlog)' == ax_c.get_ylabel()
    from auv_analysis.metrics import formation_errors
    ea, ec = formation_errors(h)
    for ax, err in ((ax_a, ea), (ax_c, ec)):
        lines = [ln for ln in ax.get_lines() if ln.get_label().startswith('auv')]
        assert len(lines) == h.n_vehicles
        for i, ln in enumerate(lines):
            assert_allclose(np.asarray(ln.get_ydata(), float), err[:, i], equal_nan=True)
    assert any('lead steady' in t for t in _texts(fig))


def test_no_switch_zoom_on_the_start(run1):
    h, _ = run1
    import dataclasses
    h0 = dataclasses.replace(h, mode=np.zeros_like(h.mode))
    figs = plots.build_figures(h0, compute_metrics(h0), 'never')
    assert 'no mode switch' in figs['xy_transition'].get_suptitle()


def test_table41_comparison_figure(run1, tmp_path):
    h, _ = run1
    fig = plots.table41_figure({'trial A': h, 'trial B': h}, title='Table 4.1')
    titles = [ax.get_title() for ax in fig.axes]
    assert len(titles) == 6 and all(f'Fig 4.{k}' in t for k, t in zip(range(3, 9), titles))
    assert _legend_labels(fig)[:2] == ['trial A', 'trial B']
    fig.savefig(tmp_path / 't41.png', dpi=plots.DPI)
    assert (tmp_path / 't41.png').stat().st_size > 10_000
    with pytest.raises(ValueError, match='at least one run'):
        plots.table41_figure({})
