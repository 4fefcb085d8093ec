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
