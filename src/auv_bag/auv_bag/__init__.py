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
Bags in the rosbag2 layout with MCAP storage (Jazzy), and the nodes that record and play them.

Modules, by concern (see docs/BAGS.md):

* :mod:`auv_bag.base` -- ``BagError`` and the records the reader yields;
* :mod:`auv_bag.schema` -- type names, the concatenated ``ros2msg`` definitions, type hashes;
* :mod:`auv_bag.serialize` -- CDR bytes of message objects as DDS sends them;
* :mod:`auv_bag.qos` -- QoS profiles as rosbag2 stores them;
* :mod:`auv_bag.metadata` -- ``metadata.yaml`` (rosbag2_bagfile_information v9);
* :mod:`auv_bag.mcapfile`, :mod:`auv_bag.reader` -- reading, with ``recover``;
* :mod:`auv_bag.writer`, :mod:`auv_bag.rewrite` -- writing, compression, repairing;
* :mod:`auv_bag.info` -- the ``ros2 bag info``-like summary (``auv bag info``);
* :mod:`auv_bag.params` -- recorder and player parameters (ParamSpec);
* :mod:`auv_bag.recorder_node`, :mod:`auv_bag.player_node`, :mod:`auv_bag.schedule` -- the
  nodes (``record``, ``play``) and the player's timing;
* :mod:`auv_bag.step_ledger` -- which lockstep steps a recording holds.
"""
