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
Only the graph drives the graph: a stray publisher fails a lockstep run loudly.

A real graph (scenario1, lockstep) runs; once the clock is running, a foreign rclpy process
(``foreign_publisher.py``) joins the domain:

* ``cmd``: a node ``/intruder`` publishes ``/auv0/cmd`` stamped with the current ``/clock``
  at ~500 Hz -- messages the stamp screen alone would accept;
* ``clock``: a second node named ``/sim_clock`` publishes ``/clock`` with jumps.

The run must fail, not finish with wrong results: every node that reads the topic stops
with one ``FATAL`` line naming the topic and the publisher, exit 3, no traceback; the clock
ends the run with status ``failed: ...`` and a non-zero exit; the last /diagnostics of a
stopped node counts the rejected messages.
"""

from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
from graph_fixtures import GraphRun, write_params  # noqa: E402
from proc_utils import start_process, stop_process  # noqa: E402
import pytest  # noqa: E402

pytestmark = pytest.mark.graph

HERE = Path(__file__).resolve().parent
N_VEH = 2
EXIT_UNTRUSTED = 3


def _diag_count(diagnostics, node: str, key: str) -> int:
    n = 0
    for arr in diagnostics:
        for st in arr.status:
            if st.name == node:
                for kv in st.values:
                    if kv.key == key:
                        n = max(n, int(kv.value))
    return n


@pytest.mark.parametrize('what, name, topic, readers, verdict', [
    ('cmd', 'intruder', '/auv0/cmd', ['sim_clock', 'auv0_dynamics_sim'],
     'foreign publisher: node /intruder'),
    ('clock', 'sim_clock', '/clock',
     ['sim_clock'] + [f'auv{i}_dynamics_sim' for i in range(N_VEH)],
     'a second publisher named /sim_clock'),
])
def test_foreign_publisher_fails_the_run(tmp_path, what, name, topic, readers, verdict):
    params = write_params(tmp_path / 'params', 'scenario1', N_VEH, 600.0)
    codes = {r: EXIT_UNTRUSTED for r in readers}
    with GraphRun(params, tmp_path / 'g', expect_codes=codes, linger=0.5) as g:
        intruder = start_process([sys.executable, HERE / 'foreign_publisher.py', what, name],
                                 g.env, g.log_dir, name='foreign')
        try:
            deadline = time.monotonic() + 60.0
            while any(p.poll() is None for p in g.procs if p.name in readers):
                assert time.monotonic() < deadline, [p.describe() for p in g.procs
                                                     if p.name in readers]
                assert intruder.poll() is None, intruder.describe()
                time.sleep(0.05)
        finally:
            stop_process(intruder)
        assert 'publishing' in intruder.stdout_text(), intruder.describe()
        for p in g.procs:
            if p.name not in readers:
                assert p.poll() is None, p.describe()   # the rest waits to be stopped
        clock_out = g.clock_proc.stdout_text()
        assert 'DONE' not in clock_out, clock_out
        assert f'[sim_clock] FAILED {topic}: {verdict}' in clock_out, clock_out
        assert g.clock_proc.returncode == EXIT_UNTRUSTED
        key = 'rejected_{}:{}'.format('foreign' if what == 'cmd' else 'duplicate', topic)
        dyn = '/auv0/dynamics_sim'
        deadline = time.monotonic() + 10.0              # the latched status, diagnostics
        while time.monotonic() < deadline and not (
                g.probe.status and g.probe.status[-1].startswith('failed')
                and _diag_count(g.probe.diagnostics, dyn, key) >= 1):
            time.sleep(0.05)
        assert g.probe.status[-1].startswith(f'failed: {topic}: {verdict}'), g.probe.status
        assert _diag_count(g.probe.diagnostics, dyn, key) >= 1, key
        for p in g.procs:
            if p.name in readers:
                err = p.stderr_path.read_text()
                fatal = [ln for ln in err.splitlines() if 'FATAL' in ln]
                assert len(fatal) == 1, err
                assert f'{topic}: ' in fatal[0] and 'exit 3' in fatal[0], fatal
    # GraphRun's post-shutdown checks: the readers exit 3, every other node 0, no traceback
