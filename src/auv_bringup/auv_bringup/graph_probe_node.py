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
Which ROS nodes answer on a domain: ``python -m auv_bringup.graph_probe_node D S``.

The launcher runs this before it starts anything (:mod:`auv_bringup.launcher`): a hidden
node on domain ``D`` (localhost discovery) collects the node names of the ROS graph for
up to ``S`` seconds, ending early once ``/sim_clock`` answers, and prints them as one JSON
list (fully qualified names) on stdout.  Exit 0; 2 on a bad argument.

The list is printed before the DDS teardown, and the teardown is bounded
(:func:`auv_common.ros.main.bounded_teardown`): a probe whose teardown hangs or crashes
(Fast DDS) has still answered.  Once it did not: a launcher got neither a line nor an
error from its probe, took the domain for free and started beside a running graph.
"""

from __future__ import annotations

import json
import sys
import time


def seen_nodes(domain_id: int, seconds: float, stop_at: str = '/sim_clock',
               report=None) -> list[str]:
    """
    Fully qualified names of the nodes on ``domain_id`` seen within ``seconds``.

    ``report(names)``, when given, is called with them before the DDS teardown.
    """
    from auv_common.ros.main import bounded_teardown
    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions
    ctx = Context()
    rclpy.init(context=ctx, domain_id=int(domain_id),
               signal_handler_options=SignalHandlerOptions.NO)
    names: set[str] = set()
    try:
        node = rclpy.create_node('_run_formation_probe', context=ctx, enable_rosout=False,
                                 start_parameter_services=False)
        deadline = time.monotonic() + float(seconds)
        try:
            while True:
                for name, ns in node.get_node_names_and_namespaces():
                    names.add(f'{ns.rstrip("/")}/{name}')
                names.discard('/_run_formation_probe')
                if stop_at in names or time.monotonic() >= deadline:
                    break
                time.sleep(0.05)
            found = sorted(names)
            if report is not None:
                report(found)
        finally:
            with bounded_teardown():
                node.destroy_node()
    finally:
        with bounded_teardown():
            rclpy.try_shutdown(context=ctx)
    return found


def main(argv=None) -> int:
    """Print the JSON list of the nodes answering on a domain."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        domain, seconds = int(argv[0]), float(argv[1])
    except (IndexError, ValueError):
        print('usage: python -m auv_bringup.graph_probe_node DOMAIN_ID SECONDS',
              file=sys.stderr)
        return 2
    seen_nodes(domain, seconds, report=lambda names: print(json.dumps(names), flush=True))
    return 0


if __name__ == '__main__':
    sys.exit(main())
