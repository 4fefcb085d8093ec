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
