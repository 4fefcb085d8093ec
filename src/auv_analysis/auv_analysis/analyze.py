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
``analyze``: metrics and the chapter-6 figures of a run, from a bag or a runner folder.

Usage (``auv analyze``, or ``ros2 run auv_analysis analyze``)::

    analyze PATH [--out DIR] [--summary] [--no-figures] [--require-complete]
            [--scenario NAME|FILE]

``PATH`` is either

* a monolithic-runner output folder (``auv run-scenario --out DIR``: ``histories.npz``), or
* a recorded bag: a rosbag2 folder (``metadata.yaml`` + ``*.mcap``) or one ``.mcap`` file,
  read with :class:`auv_bag.reader.BagReader` and decoded with the graph's own codecs
  (:mod:`auv_analysis.histories`).

It writes ``DIR/metrics.json`` (:func:`auv_analysis.metrics.compute_metrics` plus
``source``) and the figures of :mod:`auv_analysis.plots` into ``DIR`` (default
``PATH/analysis``, or ``analysis/`` beside a ``.mcap`` file), then prints the metrics
summary and the paths of the input and of every file written. ``--summary`` prints the
summary only and writes nothing; ``--no-figures`` writes ``metrics.json`` only.

L, W, the tracking slots, ``dt`` and the actuator limits of a bag come from its ``run.json``
attachment, else from the scenario file stored in it (read as plain YAML), else from
``--scenario`` (a run.json, a scenario file or a shipped scenario name), else defaults
(L = 15 m, W = 10 m, line-abreast slots, dt from the odometry stamps):
:mod:`auv_analysis.run_info`.

Errors (missing path, not a bag, truncated or corrupt bag, no vehicle topics) print one
line ``analyze: <path>: <what is wrong>; expected ..., found ...`` on stderr and exit 2.
A bag with a corrupt chunk (CRC mismatch, not decompressible: skipped by the reader) is
such an error, ``incomplete recording: skipped N MCAP chunk(s) as corrupt, M message(s)
lost: ...``; ``--recover`` analyses the rest (the line becomes a note ``lost: ...``, and
``--require-complete`` exits 1 on it).
Pure module: imports neither ``rclpy`` nor any ``*_msgs`` package.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
import json
from pathlib import Path
import sys

from auv_analysis.histories import AnalyzeError
from auv_analysis.inputs import classify, load_bag, load_run_folder, Loaded, one_line
from auv_analysis.metrics import compute_metrics, Histories, json_default, summary_lines

__all__ = ['AnalyzeError', 'Analysis', 'analyze', 'main']


@dataclass
class Analysis:
    """What :func:`analyze` produced."""

    source: Path
    kind: str                       # 'runner' | 'bag'
    histories: Histories
    metrics: dict
    scenario: str | None
    out_dir: Path | None
    metrics_path: Path | None
    figures: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _metrics(src: Path, loaded: Loaded) -> dict:
    metrics = compute_metrics(loaded.histories)
    metrics['source'] = str(src)
    metrics['source_kind'] = loaded.kind
    if loaded.scenario:
        metrics['scenario'] = loaded.scenario
    if loaded.plant:
        metrics['plant'] = loaded.plant
    if loaded.kind == 'bag':
        metrics['vehicle_topics'] = [f'/auv{i}' for i in loaded.histories.extra['vehicles']]
        metrics['config_source'] = loaded.config
        metrics['analysis_notes'] = list(loaded.notes)
    return metrics


def _write(res: Analysis, out, figures: bool) -> None:
    src = res.source
    out_dir = Path(out) if out is not None else (
        src / 'analysis' if src.is_dir() else src.parent / 'analysis')
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        res.out_dir = out_dir
        res.metrics_path = out_dir / 'metrics.json'
        res.metrics_path.write_text(json.dumps(res.metrics, indent=2, default=json_default))
        if figures:
            from auv_analysis.plots import write_figures
            title = res.scenario or (src.name if src.is_dir() else src.stem)
            res.figures = write_figures(res.histories, res.metrics, out_dir, title=title)
    except OSError as exc:              # read-only folder, full disk: one line
        where = exc.filename or out_dir
        raise AnalyzeError(f'{src}: cannot write the analysis to {out_dir}: {where}: '
                           f'{exc.strerror or exc}; expected a writable folder with free '
                           f'space (--out DIR)') from None


def analyze(path, out=None, scenario: str | None = None, write: bool = True,
            figures: bool = True, recover: bool = False) -> Analysis:
    """
    Load a run, compute its metrics, write ``metrics.json`` and the figures.

    ``path``: runner output folder, rosbag2 folder or ``.mcap`` file; ``out``: output folder
    (default ``PATH/analysis``; ``analysis/`` beside a ``.mcap`` file); ``scenario``: the run
    description of a bag that stores none; ``write`` False computes only; ``figures`` writes
    the figures (with ``write``); ``recover``: read a bag whose recorder was killed (no
    summary, no footer) linearly, every complete chunk (what was lost: in the notes).
    Raises AnalyzeError / ValueError with one-line messages.
    """
    src = Path(path)
    kind = classify(src)
    if kind == 'runner':
        loaded = load_run_folder(src)
    else:
        loaded = load_bag(src, scenario=scenario, recover=recover)
    res = Analysis(source=src, kind=kind, histories=loaded.histories,
                   metrics=_metrics(src, loaded), scenario=loaded.scenario, out_dir=None,
                   metrics_path=None, notes=list(loaded.notes))
    if write:
        _write(res, out, figures)
    return res


def build_parser(prog: str = 'analyze') -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog=prog,
        description='Metrics (metrics.json) and the thesis chapter-6 figures (PNG) of a '
                    'recorded bag or a run-scenario output folder.')
    ap.add_argument('path', help='bag folder, .mcap file, or run-scenario output folder')
    ap.add_argument('--out', default=None,
                    help='output folder (default: PATH/analysis, or analysis/ beside a '
                         '.mcap file)')
    ap.add_argument('--summary', action='store_true',
                    help='print the metrics summary only; write nothing')
    ap.add_argument('--no-figures', action='store_true', help='write metrics.json only')
    ap.add_argument('--require-complete', action='store_true',
                    help='exit 1 (after writing everything) when the analysis had to drop '
                         'steps at the end: the recording lacks the end of the run')
    ap.add_argument('--recover', action='store_true',
                    help='read a bag whose recorder was killed (no summary/footer, no '
                         'metadata.yaml): every complete chunk, linearly; and analyse a bag '
                         'with corrupt chunks without them; what was lost is printed as a '
                         'note')
    ap.add_argument('--scenario', default=None,
                    help='run.json, scenario name or YAML for a bag that stores no run '
                         'description (default: L = 15 m, W = 10 m, line abreast)')
    return ap


def _report(res: Analysis, args) -> int:
    for note in res.notes:
        print(f'analyze: note: {note}', file=sys.stderr)
    for line in summary_lines(res.metrics):
        print(line)
    if args.summary:
        return 0
    print(f'{"bag" if res.kind == "bag" else "run"}: {res.source}')
    print(f'metrics: {res.metrics_path}')
    if res.figures:
        print(f'figures: {len(res.figures)} in {res.out_dir}')
        for p in res.figures:
            print(f'  {p}')
    gaps = [n for n in res.notes if n.startswith(('dropped', 'lost'))]
    if args.require_complete and gaps:
        print(f'analyze: {args.path}: incomplete recording: {"; ".join(gaps)}',
              file=sys.stderr)
        return 1
    return 0


def main(argv=None) -> int:
    """Return the ``analyze`` executable (exit 0, or 2 with one line on stderr)."""
    args = build_parser().parse_args(argv)
    try:
        res = analyze(args.path, out=args.out, scenario=args.scenario,
                      write=not args.summary, figures=not args.no_figures,
                      recover=args.recover)
    except KeyboardInterrupt:
        return 130
    except Exception as exc:            # one line, no traceback, whatever went wrong
        msg = one_line(exc)
        if not isinstance(exc, (ValueError, OSError)):
            msg = f'{type(exc).__name__}: {msg}'
        if args.path not in msg:
            msg = f'{args.path}: {msg}'
        print(f'analyze: {msg}', file=sys.stderr)
        return 2
    return _report(res, args)


if __name__ == '__main__':
    sys.exit(main())
