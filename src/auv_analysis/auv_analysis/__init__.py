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
The analysis of a run: metrics, the thesis's chapter-6 figures, bags and runner output.

* :mod:`auv_analysis.metrics` -- :class:`~auv_analysis.metrics.Histories` and the metrics;
* :mod:`auv_analysis.plots` -- the figures;
* :mod:`auv_analysis.histories` -- histories from recorded CDR messages (the graph's codecs,
  through :mod:`auv_analysis._codecs`);
* :mod:`auv_analysis.run_info` -- L, W, slots and dt of a run (``run.json``);
* :mod:`auv_analysis.inputs` -- runner folders and bags;
* :mod:`auv_analysis.analyze` -- the ``analyze`` command (``auv analyze``).
"""
