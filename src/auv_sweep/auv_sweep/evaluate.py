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
``auv_evaluate``: pass/fail verdicts of one run against a conditions file.

Usage::

    auv_evaluate RUN_DIR_OR_BAG --conditions FILE [--json] [--scenario NAME]

``RUN_DIR_OR_BAG``: a ``run_scenario --out`` folder (``histories.npz``), a launcher
output folder (``bag/``), or a bag (rosbag2 folder or ``.mcap``).  Conditions: YAML,
:mod:`auv_sweep.conditions`.  Prints one line per condition, ``PASS`` or ``FAIL``, its name,
value and what was compared, then a total.  Exit 0 when every condition passes, 1 when any
fails, 2 for a bad conditions file or an unreadable run (one line naming the file, the key,
expected and found).
"""

from __future__ import annotations

import argparse
import json
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='auv_evaluate', description=__doc__.split('\n')[0])
    ap.add_argument('path', help='runner output folder, launcher output folder or bag')
    ap.add_argument('--conditions', required=True, help='conditions file (YAML)')
    ap.add_argument('--json', action='store_true', help='print the verdicts as JSON')
    ap.add_argument('--scenario', default=None,
                    help='scenario of a bag that stores none (L, W, slots, dt)')
    args = ap.parse_args(argv)
    from auv_sweep import backends
    from auv_sweep.conditions import ConditionsError, evaluate, load_conditions
    try:
        conditions = load_conditions(args.conditions)
    except ConditionsError as exc:
        print(f'auv_evaluate: {exc}', file=sys.stderr)
        return 2
    try:
        metrics, series, info = backends.load_run(args.path, scenario=args.scenario)
    except (backends.RunLoadError, ValueError, OSError) as exc:
        msg = backends.one_line(exc)
        if args.path not in msg:
            msg = f'{args.path}: {msg}'
        print(f'auv_evaluate: {msg}', file=sys.stderr)
        return 2
    verdicts = evaluate(conditions, metrics, series)
    failed = [v for v in verdicts if not v['passed']]
    if args.json:
        print(json.dumps({'source': info.get('source'), 'pass': not failed,
                          'verdicts': backends.json_ready(verdicts)}, indent=1))
    else:
        width = max(len(v['name']) for v in verdicts)
        for v in verdicts:
            print(f'{"PASS" if v["passed"] else "FAIL"}  {v["name"]:<{width}}  {v["detail"]}')
        print(f'{len(verdicts) - len(failed)} of {len(verdicts)} conditions pass '
              f'({info.get("source")})')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
