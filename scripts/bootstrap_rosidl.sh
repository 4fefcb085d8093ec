#!/usr/bin/env bash
# bootstrap_rosidl.sh VENV_DIR
#
# Run by the Makefile after every `pip install -r requirements.txt` into the venv (a
# reinstalled message wheel brings the foreign paths of step 3 back).
#
# Makes a venv that holds ROS 2 Jazzy from PyPI wheels (ros-jazzy-rclpy etc.) able to
# build ament_cmake + rosidl interface packages with colcon, using only PyPI wheels and
# the system cmake / C and C++ compilers. Everything it changes is inside VENV_DIR.
#
#   1. checks that every pin of the project's requirements.txt (or $ROSIDL_REQUIREMENTS)
#      is installed at its version, and pip-installs the file only when one is not
#      (after the Makefile's pip run: a check only);
#   2. copies the base interpreter's C headers into VENV_DIR/include/pythonX.Y
#      (a venv has none; the generated Python C extensions need Python.h);
#   3. rewrites the build machine's prefix (/opt/python/cpXY-cpXY) in the exported
#      CMake targets of the message wheels (share/*/cmake/*Export.cmake, target
#      <pkg>__rosidl_generator_py, INTERFACE_INCLUDE_DIRECTORIES = Python + numpy
#      headers) to ${_IMPORT_PREFIX}, i.e. the venv itself, relocatably (numpy's
#      part to where this venv's numpy keeps its headers);
#   4. rewrites the same foreign prefix in share/ament_index/resource_index/
#      parent_prefix_path/* to the "{prefix}" placeholder (cosmetic: only a
#      prefix-level setup.sh reads them and the venv has none);
#   5. checks the result.
# Idempotent: a second run installs nothing, rewrites nothing and prints "ok" lines
# (about 0.3 s on an idle machine).
#
#   bootstrap_rosidl.sh --print-cmake-args VENV_DIR   prints the colcon --cmake-args
#   the interface packages must be built with, and does nothing else.  Those args:
#   -DPython3_EXECUTABLE / -DPython3_INCLUDE_DIR keep FindPython3 on the venv's python
#   and the headers copied in step 2 (else it takes the base interpreter's headers, or
#   another python3 on PATH); -DPython3_NumPy_INCLUDE_DIR the venv's numpy;
#   -DBUILD_TESTING=OFF (no ament_lint test set-up: those wheels are not installed).
set -euo pipefail

print_args_only=0
if [ "${1:-}" = "--print-cmake-args" ]; then print_args_only=1; shift; fi
if [ $# -ne 1 ]; then
  echo "usage: $0 [--print-cmake-args] VENV_DIR" >&2
  exit 2
fi
VENV="$(cd "$1" && pwd)"
PY="$VENV/bin/python"
if [ ! -x "$PY" ]; then
  echo "bootstrap_rosidl: $PY not found (create the venv and install requirements.txt first)" >&2
  exit 1
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
REQS="${ROSIDL_REQUIREMENTS:-$(dirname "$here")/requirements.txt}"

# One interpreter start for every fact we need (the ros_wheels_bootstrapper .pth
# re-executes python once; setting its guard variable skips that, we load no ROS libs).
facts="$(_ROS_WHEELS_BOOTSTRAP_COMPLETE=1 "$PY" - <<'EOF'
import os, sys, sysconfig
print(sysconfig.get_paths()["include"])                      # base interpreter headers
print("python%d.%d" % sys.version_info[:2])
try:
    import numpy
    print(os.path.relpath(numpy.get_include(), sys.prefix))  # numpy headers, venv-relative
except ImportError:
    print("")
EOF
)"
{ read -r base_inc; read -r pyver; read -r numpy_rel; } <<<"$facts"
venv_inc="$VENV/include/$pyver"

if [ "$print_args_only" = 1 ]; then
  [ -n "$numpy_rel" ] || { echo "bootstrap_rosidl: numpy is not installed in $VENV" >&2; exit 1; }
  echo "-DPython3_EXECUTABLE=$VENV/bin/python3 -DPython3_INCLUDE_DIR=$venv_inc" \
       "-DPython3_NumPy_INCLUDE_DIR=$VENV/$numpy_rel -DBUILD_TESTING=OFF"
  exit 0
fi
say() { echo "bootstrap_rosidl: $*"; }
say "venv $VENV ($pyver)"

# --- 1. pinned wheels -------------------------------------------------------------
# lines "name==version" (extras and comments allowed); prints those not installed as pinned
unpinned() {
  _ROS_WHEELS_BOOTSTRAP_COMPLETE=1 "$PY" - "$REQS" <<'EOF'
import sys
from importlib import metadata
for line in open(sys.argv[1]):
    line = line.split("#", 1)[0].strip()
    if not line or "==" not in line:
        continue
    name, _, want = line.partition("==")
    name, want = name.split("[", 1)[0].strip(), want.split(";", 1)[0].strip()
    try:
        have = metadata.version(name)
    except metadata.PackageNotFoundError:
        have = None
    if have != want:
        print(f"{name}=={want} (installed: {have})")
EOF
}
[ -f "$REQS" ] || { echo "bootstrap_rosidl: $REQS not found" >&2; exit 1; }
missing="$(unpinned)"
if [ -n "$missing" ]; then
  say "installing pinned wheels from $REQS; not yet at the pinned version:"
  sed 's/^/    /' <<<"$missing"
  "$PY" -m pip install --quiet --disable-pip-version-check -r "$REQS" 2>&1 \
    | grep -v "^WARNING: Location 'file:" || true
  missing="$(unpinned)"
  if [ -n "$missing" ]; then
    echo "bootstrap_rosidl: pip did not install:" >&2; echo "$missing" >&2; exit 1
  fi
  # a (re)installed message wheel brings the foreign paths back: steps 3-4 fix them
else
  say "ok: all $(grep -cE '^[^#[:space:]]' "$REQS") pins of $(basename "$REQS") installed"
fi

# numpy is imported again in case step 1 just installed it
if [ -z "$numpy_rel" ]; then
  numpy_rel="$(_ROS_WHEELS_BOOTSTRAP_COMPLETE=1 "$PY" -c \
    'import os,sys,numpy;print(os.path.relpath(numpy.get_include(),sys.prefix))')"
fi

# --- 2. Python headers inside the venv -------------------------------------------
if [ ! -f "$base_inc/Python.h" ]; then
  echo "bootstrap_rosidl: no Python.h in $base_inc (the base interpreter has no headers;" \
       "on Debian: apt-get install python3.11-dev, or use a python built with headers)" >&2
  exit 1
fi
if diff -rq "$base_inc" "$venv_inc" >/dev/null 2>&1; then
  say "ok: $venv_inc has the headers of $base_inc"
else
  say "copying Python headers $base_inc -> $venv_inc"
  mkdir -p "$venv_inc"
  cp -a "$base_inc/." "$venv_inc/"
fi

# --- 3. exported CMake targets of the message wheels -----------------------------
# The foreign prefix is any /opt/python/cpXY-cpXY (manylinux build image); the venv
# has the same layout under it (include/pythonX.Y, lib/pythonX.Y/site-packages/numpy).
foreign='/opt/python/cp[0-9]+-cp[0-9]+[a-z]*'
mapfile -t cmake_files < <(grep -rlE "$foreign" --include='*.cmake' "$VENV/share" 2>/dev/null || true)
if [ "${#cmake_files[@]}" -eq 0 ]; then
  say "ok: no CMake file under share/ names /opt/python"
else
  for f in "${cmake_files[@]}"; do
    if ! grep -q '_IMPORT_PREFIX' "$f"; then
      echo "bootstrap_rosidl: $f names /opt/python but is no export file; not touched" >&2
      continue
    fi
    # numpy's headers go to wherever this venv's numpy has them (numpy 1.x: core/include)
    sed -E -i -e "s#${foreign}/lib/python[0-9.]+/site-packages/numpy/(_core|core)/include#\${_IMPORT_PREFIX}/${numpy_rel}#g" \
              -e "s#${foreign}#\${_IMPORT_PREFIX}#g" "$f"
    say "patched ${f#"$VENV"/}"
  done
fi

# --- 4. parent_prefix_path markers (cosmetic) ------------------------------------
ppp="$VENV/share/ament_index/resource_index/parent_prefix_path"
mapfile -t ppp_files < <(grep -rlE "$foreign" "$ppp" 2>/dev/null || true)
if [ "${#ppp_files[@]}" -eq 0 ]; then
  say "ok: no parent_prefix_path marker names /opt/python"
else
  for f in "${ppp_files[@]}"; do
    sed -E -i "s#${foreign}#{prefix}#g" "$f"
  done
  say "rewrote ${#ppp_files[@]} parent_prefix_path markers to {prefix}"
fi

# --- 5. checks ---------------------------------------------------------------------
fail=0
for need in "$venv_inc/Python.h" "$VENV/$numpy_rel/numpy/arrayobject.h" \
            "$VENV/share/ament_cmake/cmake/ament_cmakeConfig.cmake" \
            "$VENV/share/rosidl_default_generators/cmake/rosidl_default_generatorsConfig.cmake" \
            "$VENV/share/rosidl_core_generators/cmake/rosidl_core_generatorsConfig.cmake" \
            "$VENV/share/python_cmake_module/cmake/Modules/FindPythonExtra.cmake"; do
  [ -f "$need" ] || { echo "bootstrap_rosidl: missing $need" >&2; fail=1; }
done
# every include dir that an exported target of a wheel names must exist
while IFS= read -r dirs; do
  IFS=';' read -r -a arr <<<"$dirs"
  for d in "${arr[@]}"; do
    d="${d//\$\{_IMPORT_PREFIX\}/$VENV}"
    [ -z "$d" ] || [ -d "$d" ] || { echo "bootstrap_rosidl: an exported target names missing $d" >&2; fail=1; }
  done
done < <(sed -nE 's/.*INTERFACE_INCLUDE_DIRECTORIES "([^"]*)".*/\1/p' "$VENV"/share/*/cmake/*Export.cmake | sort -u)
[ "$fail" = 0 ] || exit 1
say "ok: checks passed"
say "build interface packages with: colcon build --symlink-install --cmake-args" \
    "-DPython3_EXECUTABLE=$VENV/bin/python3 -DPython3_INCLUDE_DIR=$venv_inc" \
    "-DPython3_NumPy_INCLUDE_DIR=$VENV/$numpy_rel -DBUILD_TESTING=OFF"
