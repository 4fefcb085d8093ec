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
The process helpers of the workspace's tests: :mod:`auv_common.testing.proc`.

Kept under this name for the tests in this folder (``from proc_utils import ...``); the
packages' own tests import :mod:`auv_common.testing.proc` directly.
"""

from auv_common.testing.proc import *  # noqa: F401,F403
from auv_common.testing.proc import (  # noqa: F401
    _signal_group, launcher_domain, ManagedProcess, process_manager, ProcessManager,
    python_exe, ros_context, ros_env, start_process, stop_process, to_plain, unique_domain_id,
    wait_for_output, wait_until, ws_executable)
