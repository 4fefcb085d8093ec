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

"""Strict YAML reading (auv_common.core.util): duplicate keys and non-UTF-8 files refused."""

from auv_common.core.util import load_yaml_strict, parse_yaml_strict, YamlFileError
import pytest


@pytest.mark.parametrize('text, key, line, first', [
    ('a: 1\nb: 2\na: 3\n', 'a', 3, 1),                      # top level
    ('x:\n  y: 1\n  z: 2\n  y: 3\n', 'y', 4, 2),             # nested
    ('- {a: 1, a: 2}\n', 'a', 1, 1),                         # flow mapping, one line
    ('true: 1\nyes: 2\n', True, 2, 1),                       # the same key spelled twice
    ('1: a\n1.0: b\n', 1.0, 2, 1),
])
def test_duplicate_key_names_file_key_and_lines(text, key, line, first):
    with pytest.raises(YamlFileError) as ei:
        parse_yaml_strict(text, 'cfg/some.yaml')
    msg = str(ei.value)
    assert '\n' not in msg
    assert msg == (f'cfg/some.yaml: duplicate key {key!r} at line {line} (first at line '
                   f'{first}); expected each key once in a mapping')


def test_valid_yaml_reads_as_safe_load():
    import yaml
    text = ('base: &b {a: 1, b: [1, 2]}\nd:\n  <<: *b\n  a: 2\nlist:\n  - {k: 1}\n  - {k: 1}\n'
            'inf: .inf\nname: caf\u00e9\n')
    assert parse_yaml_strict(text, 'x') == yaml.safe_load(text)
    assert parse_yaml_strict(text, 'x')['d'] == {'a': 2, 'b': [1, 2]}   # merge key override


def test_not_yaml_is_one_line_with_line_number():
    with pytest.raises(YamlFileError) as ei:
        parse_yaml_strict('a: [1, 2\nb: 3\n', 'f.yaml')
    assert str(ei.value).startswith('f.yaml: not valid YAML (line ')
    assert '\n' not in str(ei.value)


def test_non_utf8_file_names_file_and_byte_offset(tmp_path):
    p = tmp_path / 'latin1.yaml'
    data = 'name: ok\nnote: caf\u00e9\n'.encode('latin-1')
    p.write_bytes(data)
    with pytest.raises(YamlFileError) as ei:
        load_yaml_strict(p)
    off = data.index(b'\xe9')
    assert str(ei.value) == (f'{p}: not UTF-8 text: byte 0xe9 at offset {off} (line 2) '
                             f'cannot be decoded; expected a UTF-8 file')


def test_file_duplicate_names_the_path(tmp_path):
    p = tmp_path / 'dup.yaml'
    p.write_text('dt: 0.05\nduration: 10\ndt: 0.1\n')
    with pytest.raises(YamlFileError, match=rf'^{p}: duplicate key \'dt\' at line 3 '):
        load_yaml_strict(p)
    with pytest.raises(OSError):
        load_yaml_strict(tmp_path / 'missing.yaml')
