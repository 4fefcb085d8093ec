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
Running graph nodes: the executor, ``main`` of one node, all nodes in one process.

* Executor: the experimental C++ ``EventsExecutor`` of rclpy (about twice the message rate
  of the Python ``SingleThreadedExecutor`` here), single-threaded, spun with
  ``spin_once`` (its ``spin()`` does not serve timers in this Jazzy wheel; it does not
  support guard conditions either).  Set
  ``AUV_EXECUTOR=single`` for the classic executor.
* Shutdown: rclpy's own signal handler shuts the context down from another thread while
  a timer may still run on this one (a publisher call then raises ``RCLError: ...
  context is invalid``; seen in about 3 % of runs).  So rclpy is initialised without
  signal handlers; SIGINT and SIGTERM only set a flag, the spin loop ends, every timer is
  cancelled and every node destroyed, and only then does the context go down.
* All in one process (like a component container): :func:`container_main` creates every
  node of a ``nodes.txt`` in one process on one executor.  The node classes come from the
  ``auv_common.components`` entry points each package declares (exe name ->
  ``module:Class``), so this package names no other package.  Its nodes hand each other
  their lockstep inputs in-process (:mod:`auv_common.ros.local_bus`).
* Bounded teardown (:func:`bounded_teardown`): Fast DDS 2.14 can deadlock while a
  process destroys its endpoints (the main thread waits in
  ``ResourceEvent::unregister_timer``; at the stop of 2 of 5 runs of 33 processes at 30
  vehicles with shared memory).  The main thread is then blocked in C code, so a
  Python signal handler never runs, and a Python thread cannot be relied on either
  (pybind11 calls keep the GIL unless they release it).
  The teardown therefore runs under a ``SIGALRM`` timer whose handler is faulthandler's
  (C: it prints every thread's Python stack to stderr) chained to the default action: the
  process ends *killed by SIGALRM* ``TEARDOWN_TIMEOUT_S`` after its teardown began, which
  the launcher reports as a warning when the run had finished.
"""

from __future__ import annotations

from contextlib import contextmanager
import faulthandler
import os
import signal
import sys
from typing import Callable, Iterable, Sequence

from auv_common.ros.local_bus import close_bus, open_bus
from auv_common.ros.params import fatal_line, ParamError
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

__all__ = ['make_executor', 'spin_nodes', 'main_for', 'container_main', 'components',
           'read_nodes_file', 'init_without_signal_handlers', 'bounded_teardown',
           'TEARDOWN_TIMEOUT_S']

COMPONENT_GROUP = 'auv_common.components'
_STOP: list[int] = []
SPIN_SLICE_S = 0.25             # wall s a spin_once waits for an event
TEARDOWN_TIMEOUT_S = 8.0        # wall s a process's DDS teardown may take (launcher: 10 s)


@contextmanager
def bounded_teardown(seconds: float | None = None):
    """
    Run the ``with`` body (destroy nodes, shut rclpy down) for at most ``seconds``.

    ``seconds`` None: ``AUV_TEARDOWN_TIMEOUT_S`` (the launcher sets it 2 s under its
    ``--stop-timeout``), else :data:`TEARDOWN_TIMEOUT_S`.

    Past that, a ``SIGALRM`` prints the Python stack of every thread to stderr and ends
    the process with the default action of the signal (killed by SIGALRM); see the
    module docstring for why a Python-level timeout cannot do this.  ``seconds`` <= 0:
    no bound.  The timer and the handler are removed when the body returns.
    """
    if seconds is None:
        seconds = float(os.environ.get('AUV_TEARDOWN_TIMEOUT_S') or TEARDOWN_TIMEOUT_S)
    seconds = float(seconds)
    if seconds <= 0:
        yield
        return
    previous = signal.signal(signal.SIGALRM, signal.SIG_DFL)
    faulthandler.register(signal.SIGALRM, file=sys.stderr, all_threads=True, chain=True)
    sys.stderr.flush()
    sys.stdout.flush()
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        faulthandler.unregister(signal.SIGALRM)
        signal.signal(signal.SIGALRM, previous)


def _on_signal(signum, _frame) -> None:
    _STOP.append(signum)


def init_without_signal_handlers(args=None) -> None:
    """``rclpy.init`` whose SIGINT / SIGTERM only end the spin loop (see the docstring)."""
    _STOP.clear()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)


def make_executor():
    kind = os.environ.get('AUV_EXECUTOR', 'events')
    if kind == 'single':
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


def _stop_timers(nodes) -> None:
    for n in nodes:
        for t in list(getattr(n, 'timers', ())):
            try:
                t.cancel()
            except Exception:           # noqa: BLE001 - already gone
                pass


def _finished(nodes: Sequence, watch: Sequence) -> list:
    """Return the nodes of ``watch`` that finished, then any node that failed (halted)."""
    return [n for n in watch if n.done.done()] + [
        n for n in nodes if n.done.done() and n.exit_code != 0]


def spin_nodes(nodes: Sequence, until: Iterable | None = None) -> int:
    """
    Spin ``nodes`` on one executor until a node in ``until`` (default all) finishes.

    A signal also ends the spin; returns the exit code of the node that finished (0
    otherwise).  One ``spin_once`` per event; the nodes' ``done`` futures raise a flag, so
    the loop looks at the nodes only when one has finished (not per message: that was
    O(nodes) per message in a container of 93 nodes).
    """
    ex = make_executor()
    for n in nodes:
        ex.add_node(n)
    watch = list(until) if until is not None else list(nodes)
    finished: list = []
    for n in nodes:
        n.done.add_done_callback(finished.append)
    code = 0
    try:
        while rclpy.ok() and not _STOP:
            if finished:
                done = _finished(nodes, watch)
                if done:
                    code = done[-1].exit_code if done[-1].exit_code else done[0].exit_code
                    break
                finished.clear()        # a node finished that ends nothing (not watched)
            ex.spin_once(timeout_sec=SPIN_SLICE_S)
    except ExternalShutdownException:
        pass
    finally:
        _stop_timers(nodes)
        for n in nodes:
            ex.remove_node(n)
        try:
            ex.shutdown(timeout_sec=0.5)
        except TypeError:
            ex.shutdown()
    return code


def _spin(nodes: Sequence, until: Iterable | None = None) -> int:
    """
    :func:`spin_nodes`; with ``AUV_PROFILE_DIR`` set, under cProfile (developer aid).

    The profile (the spinning thread's CPU time) goes to ``<AUV_PROFILE_DIR>/<first
    node's fqn>.prof``.
    """
    folder = os.environ.get('AUV_PROFILE_DIR')
    if not folder:
        return spin_nodes(nodes, until)
    import cProfile
    import time
    pr = cProfile.Profile(time.thread_time)     # CPU of this thread: waiting left out
    try:
        return pr.runcall(spin_nodes, nodes, until)
    finally:
        pr.dump_stats(os.path.join(folder, nodes[0].fqn.strip('/').replace('/', '_') + '.prof'))


def shutdown_rclpy() -> None:
    """
    Shut rclpy down and destroy its context (the DDS participant) now.

    Left to the interpreter's exit, the participant is destroyed during finalization,
    outside :func:`bounded_teardown`; when 93 processes left at once, 35 of them were
    still there 10 s after SIGINT and the launcher's SIGTERM killed them (killed by
    SIGTERM, exit 1).
    """
    rclpy.try_shutdown()
    from rclpy.utilities import get_default_context
    get_default_context().destroy()


def main_for(factory: Callable[[], object], args=None) -> int:
    """Jazzy-style main of one node: init, spin, clean exit; FATAL line + 2 on bad params."""
    init_without_signal_handlers(args)
    node = None
    code = 0
    try:
        node = factory()
        code = _spin([node])
    except ParamError as exc:
        fatal_line(exc.fqn, str(exc))
        node = exc.node
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        with bounded_teardown():
            if node is not None:
                node.destroy_node()
            shutdown_rclpy()
    return code


# ---------------------------------------------------------------------------------------
# all nodes in one process (like a component container)

def components() -> dict[str, object]:
    """Map exe name -> entry point of the node class (group ``auv_common.components``)."""
    from importlib.metadata import entry_points
    return {ep.name: ep for ep in entry_points(group=COMPONENT_GROUP)}


def read_nodes_file(path: str) -> list[tuple[str, str, str, str]]:
    """``nodes.txt``: one node per line, ``<pkg> <exe> <namespace or /> <node_name>``."""
    rows = []
    with open(path, encoding='utf-8') as fh:
        for line in fh:
            line = line.split('#', 1)[0].strip()
            if line:
                pkg, exe, ns, name = line.split()[:4]
                rows.append((pkg, exe, ns, name))
    return rows


def container_main(argv: Sequence[str] | None = None) -> int:
    """
    All graph nodes of a ``nodes.txt`` in this process, on one executor.

    Usage: ``graph_container NODES_TXT --ros-args --params-file P``.  Nodes whose exe is
    not a registered component (e.g. the recorder) are skipped (the launcher runs them
    as processes).  Ends when the sim clock finishes.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0].startswith('-'):
        print('usage: graph_container NODES_TXT --ros-args --params-file PARAMS',
              file=sys.stderr)
        return 1
    rows = read_nodes_file(argv[0])
    registry = components()
    init_without_signal_handlers([sys.argv[0]] + argv[1:])
    nodes: list = []
    code = 0
    open_bus(f'{ns.rstrip("/")}/{name}' for _pkg, exe, ns, name in rows if exe in registry)
    try:
        for _pkg, exe, ns, name in rows:
            if exe in registry:
                cls = registry[exe].load()
                nodes.append(cls(namespace=None if ns == '/' else ns, node_name=name))
        clocks = [n for n in nodes if n.get_name() == 'sim_clock']
        code = _spin(nodes, until=clocks or None)
    except ParamError as exc:
        fatal_line(exc.fqn, str(exc))
        nodes.append(exc.node)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        with bounded_teardown():
            for n in nodes:
                n.destroy_node()
            close_bus()
            shutdown_rclpy()
    return code


if __name__ == '__main__':
    sys.exit(container_main())
