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
Copy a bag into a new, complete one (e.g. a bag whose recorder was killed).

Pure module (the bag reader and writer).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict

from auv_bag.reader import BagReader
from auv_bag.writer import BagWriter

__all__ = ['rewrite_bag']


def rewrite_bag(src, dst, *, recover: bool = True, compression: str = 'none',
                compression_preset: str = 'default') -> Dict[str, Any]:
    """
    Copy ``src`` into a new, complete, indexed bag ``dst``; return the new bag's summary.

    Topics, QoS, attachments, metadata records, custom data and both timestamps of every
    message are carried over; a recovered source is noted in ``custom_data``
    (``auv_bringup.recovered_from``), corrupt chunks of the source that were skipped in
    ``auv_bag.corrupt_chunks_skipped`` (:meth:`BagReader.integrity_line`).
    """
    reader = BagReader(src, recover=recover)
    with BagWriter(dst, compression=compression,
                   compression_preset=compression_preset) as writer:
        for name, topic in reader.topics().items():
            writer.add_topic(name, topic.type, topic.qos, topic.type_hash,
                             topic.serialization_format)
        for a in reader.attachments():
            writer.add_attachment(a.name, a.data, a.media_type, a.create_time_ns)
        for name, data in reader.metadata().items():
            writer.add_metadata(name, data)
        for key, value in (reader.bag_metadata().get('custom_data') or {}).items():
            writer.set_custom_data(key, value)
        if reader.recovered:
            writer.set_custom_data('auv_bringup.recovered_from', str(Path(src)))
        for m in reader.raw_messages():
            writer.write(m.topic, m.data, m.log_time_ns, m.publish_time_ns)
        lost = reader.integrity_line()
        if lost is not None:
            writer.set_custom_data('auv_bag.corrupt_chunks_skipped', lost)
        return writer.close()
