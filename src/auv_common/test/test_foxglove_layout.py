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

"""docs/foxglove/formation_layout.json: valid JSON, every panel placed, every topic real."""

import json
from pathlib import Path
import re

from auv_common.core import topics as T

LAYOUT = Path(__file__).resolve().parents[3] / 'docs' / 'foxglove' / 'formation_layout.json'


def _leaves(node):
    if isinstance(node, str):
        return [node]
    return _leaves(node['first']) + _leaves(node['second'])


def test_layout_places_every_panel_on_graph_topics():
    doc = json.loads(LAYOUT.read_text())
    assert sorted(_leaves(doc['layout'])) == sorted(doc['configById'])
    graph = set(T.per_step_topics(3)) | {T.topic(k, i) for k in ('markers', 'tf')
                                         for i in range(3)}
    cfg = doc['configById']
    used = set(cfg['3D!formation']['topics']) | {cfg['RawMessages!packet']['topicPath']}
    for name in ('Plot!speed', 'Plot!rudder'):
        used |= {re.split(r'\.', p['value'], maxsplit=1)[0] for p in cfg[name]['paths']}
    assert used <= graph, used - graph
    assert cfg['3D!formation']['followTf'] == 'map'
