"""DDS isolation between concurrent test runs: domain ids are claimed with lock files."""

import ast
import subprocess
import sys
from pathlib import Path

import conftest

ROOT = Path(__file__).resolve().parents[1]


def _in_child(code: str) -> str:
    out = subprocess.run([sys.executable, '-c', f'import conftest as c; {code}'], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_other_process_skips_the_ids_this_one_holds():
    mine = conftest.unique_domain_id()
    assert mine in conftest._held and 101 <= mine <= 231
    assert conftest._BASE in conftest._held and 1 <= conftest._BASE <= 100
    # another process starting its search at our id gets the next free one, not ours
    other = int(_in_child(f'print(c._claim(101, 131, {mine - 101}))'))
    assert other != mine and other not in conftest._held
    base = int(_in_child(f'print(c._claim(1, 100, {conftest._BASE - 1}))'))
    assert base != conftest._BASE


def test_ids_are_released_when_the_process_exits():
    # a child claims an id and exits; the id is free again for the next claim
    first = int(_in_child('print(c._claim(101, 131, 0))'))
    again = int(_in_child('print(c._claim(101, 131, 0))'))
    assert first == again


def test_ids_of_one_process_are_all_distinct_until_the_range_is_used_up():
    got = _in_child('print(sorted(set(c.unique_domain_id() for _ in range(20))))')
    assert len(ast.literal_eval(got)) == 20
