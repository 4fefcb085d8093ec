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
``auv``: one command for the workspace's tools, so that no generic name goes on PATH.

Usage::

    auv bag info BAG [--recover]          summary of a bag, like ros2 bag info
    auv bag play BAG [options]            replay a bag, like ros2 bag play
    auv bag record --ros-args -p ...      record the graph's topics to a bag
    auv analyze PATH [options]            metrics and figures of a bag or a runner folder
    auv run [SCENARIO] [opts]             the node graph of a scenario (run_formation)
    auv run-scenario [SCENARIO] [opts]    the monolithic reference runner (no ROS)
    auv make-params SCENARIO --out DIR    params.yaml, nodes.txt and run.json of a run
    auv bench [options]                   node graph against runner speed
    auv sweep SPEC --out DIR [options]    a batch sweep of seeded runs (auv_sweep)
    auv evaluate RUN --conditions FILE    mission conditions on a run or a bag

Each subcommand runs the ``main`` of its package's module with the rest of the command line
(``auv bag play --help`` shows the player's options); the same programs are installed as
``lib/<pkg>/<exe>`` for ``ros2 run`` (``ros2 run auv_bag play``, ``ros2 run auv_analysis
analyze``, ``ros2 run auv_bringup run_scenario`` ...).  Modules are imported on use, so
``auv bag info`` does not load rclpy.
"""

from __future__ import annotations

import importlib
import sys

__all__ = ['COMMANDS', 'main', 'usage']

# subcommand words -> (module, what it does)
COMMANDS = {
    ('bag', 'info'): ('auv_bag.info', 'summary of a bag, like ros2 bag info'),
    ('bag', 'play'): ('auv_bag.player_node', 'replay a bag, like ros2 bag play'),
    ('bag', 'record'): ('auv_bag.recorder_node', "record the graph's topics to a bag"),
    ('analyze',): ('auv_analysis.analyze', 'metrics and figures of a bag or a runner folder'),
    ('run',): ('auv_bringup.launcher', 'the node graph of a scenario (run_formation)'),
    ('run-scenario',): ('auv_bringup.runner', 'the monolithic reference runner (no ROS)'),
    ('make-params',): ('auv_bringup.graph_params', 'params.yaml, nodes.txt and run.json of a run'),
    ('bench',): ('auv_bringup.bench', 'speed of the node graph in each layout and of its '
                 'no-math floor, in one run'),
    ('sweep',): ('auv_sweep.cli', 'a batch sweep of seeded runs (Dask)'),
    ('evaluate',): ('auv_sweep.evaluate', 'mission conditions on a run or a bag'),
}


def usage(prefix: tuple = ()) -> str:
    """Return the command list (the ones under ``prefix``, e.g. ``('bag',)``)."""
    rows = [(' '.join(words), text) for words, (_, text) in COMMANDS.items()
            if words[:len(prefix)] == prefix]
    width = max(len(name) for name, _ in rows)
    return ('usage: auv ' + (' '.join(prefix) + ' ' if prefix else '') + 'COMMAND [ARGS ...]\n\n'
            + '\n'.join(f'  auv {name.ljust(width)}  {text}' for name, text in rows)
            + '\n\n`auv COMMAND --help` shows the options of a command.')


def _find(argv: list) -> tuple | None:
    for words in sorted(COMMANDS, key=len, reverse=True):
        if tuple(argv[:len(words)]) == words:
            return words
    return None


def main(argv=None) -> int:
    """Dispatch ``auv WORDS... ARGS`` to the command's ``main`` (its exit code)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    words = _find(argv)
    if words is None:
        prefix = ('bag',) if argv[:1] == ['bag'] else ()
        asked = argv[len(prefix):len(prefix) + 1] in ([], ['-h'], ['--help'])
        if asked:
            print(usage(prefix))
            return 0
        print(f'auv: unknown command {" ".join(argv[:len(prefix) + 1])!r}\n{usage(prefix)}',
              file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[words][0])
    sys.argv = ['auv ' + ' '.join(words)] + argv[len(words):]
    return module.main()


if __name__ == '__main__':
    sys.exit(main())
