# rosdep rules for the keys this workspace's package.xml files use that the public rules
# (github.com/ros/rosdistro rosdep/*.yaml) do not define.  To use them:
#   echo "yaml file://$PWD/rosdep.yaml" | sudo tee /etc/ros/rosdep/sources.list.d/10-auv-formation.list
#   rosdep update && rosdep install --from-paths src --ignore-src -y
# The versions this workspace is tested with are pinned in requirements.txt.
python3-mcap:
  debian:
    pip:
      packages: [mcap]
  ubuntu:
    pip:
      packages: [mcap]
python3-dask:
  debian:
    pip:
      packages: [dask]
  ubuntu:
    pip:
      packages: [dask]
python3-distributed:
  debian:
    pip:
      packages: [distributed]
  ubuntu:
    pip:
      packages: [distributed]
python3-zstandard:
  debian:
    pip:
      packages: [zstandard]
  ubuntu:
    pip:
      packages: [zstandard]
