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

"""Formation shapes and slot assignment (thesis Figs 5.1, 5.2)."""

from formation_planner.formation import assign_slots, Formation, line_abreast, search_triangle
import numpy as np
from numpy.testing import assert_allclose
import pytest


def test_search_triangle_hand_case():
    f = search_triangle(5, 10.0, 4.0)
    assert f.name == 'search'
    assert f.slots == ((0.0, 0.0), (-10.0, 4.0), (-10.0, -4.0), (-20.0, 8.0), (-20.0, -8.0))


def test_line_abreast_hand_case():
    f = line_abreast(5, 10.0)
    assert f.name == 'track'
    assert f.slots == ((0.0, 0.0), (0.0, 10.0), (0.0, -10.0), (0.0, 20.0), (0.0, -20.0))


@pytest.mark.parametrize('n', range(1, 10))
def test_search_triangle_any_n(n):
    f = search_triangle(n, 7.0, 5.0)
    s = np.array(f.slots)
    assert len(f) == n and s.shape == (n, 2)
    assert f.slots[0] == (0.0, 0.0)
    assert len(set(f.slots)) == n
    if n > 1:
        assert np.all(s[1:, 0] < 0.0)                   # every wing behind the lead
        rank = (np.arange(1, n) + 1) // 2
        assert_allclose(-s[1:, 0], 7.0 * rank)
        assert_allclose(np.abs(s[1:, 1]), 5.0 * rank)
        assert_allclose(np.sign(s[1:, 1]), [1.0 if k % 2 else -1.0 for k in range(1, n)])


@pytest.mark.parametrize('n', range(1, 10))
def test_line_abreast_any_n(n):
    f = line_abreast(n, 12.0)
    s = np.array(f.slots)
    assert f.slots[0] == (0.0, 0.0)
    assert len(set(f.slots)) == n
    assert_allclose(s[:, 0], 0.0)
    gaps = np.diff(np.sort(s[:, 1]))
    assert_allclose(gaps, 12.0)                         # equal spacing W, no holes
    # lead in the centre: balanced for odd n, one extra vehicle to port for even n
    assert_allclose(s[:, 1].sum(), 12.0 * (n // 2) if n % 2 == 0 else 0.0, atol=1e-9)


@pytest.mark.parametrize('call, match', [
    (lambda: search_triangle(0, 1.0, 1.0), 'expected an integer >= 1, found 0'),
    (lambda: search_triangle(2.5, 1.0, 1.0), 'found 2.5'),
    (lambda: search_triangle(3, -1.0, 1.0), "'search'.*along.*found -1.0"),
    (lambda: search_triangle(3, 1.0, 0.0), "'search'.*cross.*found 0.0"),
    (lambda: line_abreast(3, 0.0), "'track'.*spacing.*> 0.*found 0.0"),
    (lambda: line_abreast(3, float('nan')), 'spacing'),
    (lambda: Formation('x', ()), "'x'.*at least 1 slot"),
    (lambda: Formation('x', ((1.0, 0.0),)), "'x'.*slot 0.*\\(0, 0\\)"),
    (lambda: Formation('x', ((0.0, 0.0), (1.0, 1.0), (1.0, 1.0))), "'x'.*distinct"),
    (lambda: Formation('x', ((0.0, 0.0), (float('inf'), 1.0))), "'x'.*slot 1.*finite"),
])
def test_formation_errors(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_require_names_formation_expected_found():
    f = line_abreast(2, 10.0, name='track')
    assert f.require(2) is f
    with pytest.raises(ValueError, match="formation 'track'.*at least 3 slots.*found 2"):
        f.require(3)


def test_formation_accepts_list_and_is_frozen():
    f = Formation('custom', [(0, 0), (-5, 3)])
    assert f.slots == ((0.0, 0.0), (-5.0, 3.0))
    with pytest.raises(AttributeError):
        f.name = 'other'


@pytest.mark.parametrize('alive, expected', [
    ([0, 1, 2], {0: 0, 1: 1, 2: 2}),
    ([1, 2], {1: 0, 2: 1}),                 # lead lost: 1 takes over, 2 moves up
    ([0, 2], {0: 0, 2: 1}),
    ({4, 2, 7}, {2: 0, 4: 1, 7: 2}),
    ([3], {3: 0}),
    ([2, 2, 0], {0: 0, 2: 1}),
    ([np.int64(1), np.int64(0)], {0: 0, 1: 1}),
])
def test_assign_slots(alive, expected):
    assert assign_slots(alive) == expected


def test_assign_slots_errors():
    with pytest.raises(ValueError, match='index.*found -1'):
        assign_slots([0, -1])
    with pytest.raises(ValueError, match='index.*found 1.5'):
        assign_slots([0, 1.5])
    f = line_abreast(2, 5.0)
    assert f.assign_slots([3, 5]) == {3: 0, 5: 1}
    with pytest.raises(ValueError, match="'track'.*at least 3.*found 2"):
        f.assign_slots([0, 1, 2])
