"""``auv``: the workspace's one command on PATH (see :mod:`auv_cli.main`)."""
