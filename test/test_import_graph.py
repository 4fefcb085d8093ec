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
Imports follow meaning: each package imports only the layers below it, never sideways.

    auv_common                      the graph runtime (core + ros)
    auv_dynamics_sim                the vehicle model and its simulator
    auv_lq_controller               designed on that model (imports auv_dynamics_sim)
    formation_planner, target_sim,  the guidance, the world and the water between the
    auv_acomms                      vehicles (the acoustic channel)
    auv_bag                         bag I/O, recorder, player
    auv_analysis                    metrics and figures of runs and bags
    auv_bringup                     scenarios, the runner, node parameters, launchers
    auv_sweep, auv_cli              batch sweeps; the one command

(the interface packages have no Python of their own).  Tests may reach upward for their
reference values (e.g. analysis tests run the runner); the packages' code may not.
"""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / 'src'
ALLOWED = {
    'auv_common': set(),
    'auv_dynamics_sim': {'auv_common'},
    'auv_lq_controller': {'auv_common', 'auv_dynamics_sim'},
    'formation_planner': {'auv_common'},
    'target_sim': {'auv_common'},
    'auv_acomms': {'auv_common'},
    'auv_bag': {'auv_common'},
    'auv_analysis': {'auv_common', 'auv_bag', 'formation_planner', 'auv_acomms'},
    'auv_bringup': {'auv_common', 'auv_dynamics_sim', 'auv_lq_controller', 'formation_planner',
                    'target_sim', 'auv_acomms', 'auv_bag', 'auv_analysis'},
    'auv_sweep': {'auv_common', 'auv_bag', 'auv_analysis', 'auv_bringup', 'auv_dynamics_sim',
                  'auv_lq_controller', 'formation_planner', 'target_sim', 'auv_acomms'},
    'auv_cli': {'auv_common', 'auv_bag', 'auv_analysis', 'auv_bringup', 'auv_sweep'},
}


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name.split('.')[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module.split('.')[0])
    return out


INTERFACES = {'auv_interfaces', 'tf2_msgs'}       # message packages: layer 0, open to all


def project_imports() -> dict[str, dict[str, set[str]]]:
    """Map package -> {imported project package -> files that import it} (code, not tests)."""
    pkgs = {p.parent.name for p in SRC.glob('*/package.xml')} - INTERFACES
    graph: dict[str, dict[str, set[str]]] = {}
    for pkg in sorted(pkgs):
        code = SRC / pkg / pkg
        if not code.is_dir():
            continue                        # interface packages: no Python
        deps: dict[str, set[str]] = {}
        for f in code.rglob('*.py'):
            for imp in _imports(f) & pkgs - {pkg}:
                deps.setdefault(imp, set()).add(str(f.relative_to(SRC)))
        graph[pkg] = deps
    return graph


def test_every_package_imports_only_the_layers_below():
    graph = project_imports()
    assert set(graph) == set(ALLOWED), set(graph) ^ set(ALLOWED)
    bad = {pkg: {d: sorted(files) for d, files in deps.items() if d not in ALLOWED[pkg]}
           for pkg, deps in graph.items()}
    assert not any(bad.values()), bad


def test_the_allowed_graph_has_no_cycle():
    seen, stack = set(), set()

    def visit(p):
        assert p not in stack, f'cycle through {p}'
        if p in seen:
            return
        stack.add(p)
        for d in ALLOWED[p]:
            visit(d)
        stack.discard(p)
        seen.add(p)
    for p in ALLOWED:
        visit(p)
