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
Test support for the workspace's packages: DDS isolation and real-process helpers.

* :mod:`auv_common.testing.plugin`: a pytest plugin (entry point ``auv_dds_isolation``,
  loaded by every pytest run in an environment where this package is installed, so
  ``colcon test`` and ``make test`` both get it): each pytest process claims its own ROS
  domain, keeps discovery on localhost and logs to a temp dir.
* :mod:`auv_common.testing.domains`: the claims (:func:`unique_domain_id`, :func:`claim_fd`)
  through :mod:`auv_common.core.domains`, the lock files the launcher and the sweeps use.
* :mod:`auv_common.testing.proc`: start / stop / wait for real processes, rclpy contexts of
  their own, message -> plain data.

Test code only: this subpackage imports pytest (a test dependency of the packages that use
it), nothing in the graph imports it.
"""
