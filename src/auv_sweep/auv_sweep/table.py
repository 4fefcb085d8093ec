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
Case records and the results table.  Pure (stdlib only).

Each finished case is one JSON file ``DIR/cases/<key>.json`` written atomically (a temp
file in the same folder, fsync, rename), so a killed sweep leaves either the whole record
or none.  ``DIR/results.csv`` is regenerated from the records (also atomically) and holds
one row per finished case of the current spec, in design order:

    <grid / sample keys, as dotted>, seed, <metrics, flattened>, verdict.<name>..., pass,
    wall_time_s, case, error

Metric columns are the union over the rows of the flattened metrics (dicts by key, lists
by index: ``target_frame.lead.cross_offset_steady_m``, ``vehicles.1.rudder_sat_flips``,
``links.total.delivered``), numbers, booleans and nulls only (text entries are left out),
sorted with numeric components compared as numbers, so the order depends neither on which
cases are done nor on the engine.  Values: floats as ``repr`` (exact round trip), ``nan``,
``inf``; null as an empty cell; booleans ``True`` / ``False``.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
import tempfile

RECORD_FORMAT = 1


def flatten(obj, prefix: str = '') -> dict:
    """Nested metrics -> ``{dotted key: number | bool | None}`` (text left out)."""
    out: dict = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.update(flatten(v, f'{prefix}{k}.'))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            out.update(flatten(v, f'{prefix}{i}.'))
    elif obj is None or isinstance(obj, (bool, int, float)):
        out[prefix[:-1]] = obj
    return out


def natural_key(column: str) -> tuple:
    """Sort key: dotted components, numbers as numbers, text case-insensitively."""
    return tuple((0, int(p), '') if p.isdigit() else (1, 0, p.lower() + '\0' + p)
                 for p in column.split('.'))


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that readers see the old file or the new one, whole."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f'.{path.name}.', suffix='.tmp', dir=path.parent)
    try:
        with os.fdopen(fd, 'w') as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def write_record(cases_dir: Path, record: dict) -> Path:
    """``cases_dir/<key>.json``, atomically; never replaces an existing record."""
    path = Path(cases_dir) / f'{record["key"]}.json'
    if path.exists():
        return path
    write_atomic(path, json.dumps(record, indent=1, sort_keys=False))
    return path


def load_records(cases_dir: Path) -> dict:
    """``{key: record}`` of every complete record in ``cases_dir`` (temp files ignored)."""
    out = {}
    d = Path(cases_dir)
    if not d.is_dir():
        return out
    for p in sorted(d.glob('*.json')):
        if p.name.startswith('.'):
            continue
        try:
            rec = json.loads(p.read_text())
        except (OSError, ValueError):
            continue                    # not ours or damaged by hand: computed again
        if isinstance(rec, dict) and rec.get('key') == p.stem:
            out[p.stem] = rec
    return out


def remove_stale_temps(cases_dir: Path) -> int:
    """Delete the temp files a killed sweep left (never a finished record)."""
    n = 0
    for p in Path(cases_dir).glob('.*.tmp'):
        try:
            p.unlink()
            n += 1
        except FileNotFoundError:
            pass
    return n


def columns(keys: list[str], records: list[dict], verdict_names: list[str]) -> list[str]:
    """Return the header of results.csv (see the module docstring)."""
    metric_cols = set()
    for r in records:
        metric_cols.update(flatten(r.get('metrics') or {}))
    cols = list(keys) + ['seed'] + sorted(metric_cols, key=natural_key)
    if verdict_names:
        cols += [f'verdict.{n}' for n in verdict_names] + ['pass']
    return cols + ['wall_time_s', 'case', 'error']


def row(record: dict, keys: list[str], verdict_names: list[str]) -> dict:
    """
    Return the results.csv row of a case record, column -> value.

    ``params`` and ``seed`` as the current spec labels the case.
    """
    out = {k: record['params'].get(k) for k in keys}
    out['seed'] = record['seed']
    out.update(flatten(record.get('metrics') or {}))
    if verdict_names:
        got = {v['name']: v['passed'] for v in record.get('verdicts') or []}
        for n in verdict_names:
            out[f'verdict.{n}'] = got.get(n)
        out['pass'] = record.get('pass')
    out['wall_time_s'] = record.get('wall_time_s')
    out['case'] = record['key']
    out['error'] = record.get('error')
    return out


def _cell(v) -> str:
    if v is None:
        return ''
    if isinstance(v, bool):
        return 'True' if v else 'False'
    if isinstance(v, float):
        return repr(v)
    return str(v)


def csv_text(keys: list[str], records: list[dict], verdict_names: list[str]) -> str:
    """results.csv of ``records`` (already in design order)."""
    cols = columns(keys, records, verdict_names)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(cols)
    for r in records:
        values = row(r, keys, verdict_names)
        w.writerow([_cell(values.get(c)) for c in cols])
    return buf.getvalue()


def read_csv(path: Path) -> tuple[list[str], list[dict]]:
    """(header, rows as {column: text}) of a results.csv."""
    with open(path, newline='') as fh:
        reader = csv.reader(fh)
        header = next(reader)
        return header, [dict(zip(header, r)) for r in reader]


def to_number(text: str) -> float:
    """Parse a results.csv cell as a float: '' and text -> NaN, True/False -> 1/0."""
    if text in ('True', 'False'):
        return 1.0 if text == 'True' else 0.0
    try:
        return float(text)
    except ValueError:
        return float('nan')
