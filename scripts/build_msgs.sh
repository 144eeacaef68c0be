#!/usr/bin/env bash
# Build the in-tree interface packages msgs/baxter_core_msgs, msgs/tf2_msgs (TFMessage), msgs/control_msgs (a subset:
# FollowJointTrajectory and its messages) and this project's own msgs/baxter_dac_msgs into the project venv.
#
# Usage: scripts/build_msgs.sh [VENV]        (VENV defaults to <repo>/.venv)
#
# The packages are named here explicitly (control_msgs and tf2_msgs carry a COLCON_IGNORE so that a colcon
# workspace on a real Jazzy install never builds it over apt's control_msgs; the copy made here
# drops that marker). They are copied to VENV/msgs_ws/src and built there with colcon
# (--merge-install) with VENV itself as the install base, i.e. exactly the
# layout of the ROS 2 PyPI wheels:
#   VENV/lib/lib<pkg>__*.so                       next to the wheels' libraries;
#       the ros-wheels-bootstrapper .pth re-executes every venv python with
#       VENV/lib on LD_LIBRARY_PATH, which the type-support dispatch needs (it
#       dlopen()s lib<pkg>__rosidl_typesupport_fastrtps_c.so by bare name, so an
#       RPATH alone is not enough)
#   VENV/lib/python3.X/site-packages/<pkg>        importable, no .pth
#   VENV/share/<pkg>, VENV/share/ament_index/...  found by
#       ament_index with AMENT_PREFIX_PATH=VENV (the value the wheels need too)
# Nothing has to be sourced afterwards.
#
# Idempotent: skipped when a stamp (hash of the package files, this script and
# the interpreter) matches and the installed interfaces import. Safe to run
# concurrently (flock).
set -euo pipefail

log() { printf 'build_msgs: %s\n' "$*" >&2; }
die() { log "ERROR: $*"; exit 1; }

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV_ARG="${1:-$REPO/.venv}"
[[ -d "$VENV_ARG" ]] || die "venv '$VENV_ARG' does not exist (create it and pip install -r requirements.txt first)"
VENV="$(cd "$VENV_ARG" && pwd)"
PY="$VENV/bin/python"
[[ -x "$PY" ]] || die "'$PY' not found: '$VENV' is not a venv"

PKGS=(baxter_core_msgs control_msgs tf2_msgs baxter_dac_msgs)
for PKG in "${PKGS[@]}"; do
  [[ -f "$REPO/msgs/$PKG/package.xml" ]] || die "package source '$REPO/msgs/$PKG' not found"
done
WS="$VENV/msgs_ws"
STAMP="$WS/.stamp"
BUILD_LOG="$WS/build.log"
SITE="$("$PY" -c 'import sysconfig; print(sysconfig.get_path("purelib"))')"

# Clean environment for every tool we run: the venv only, never a sourced
# /opt/ros or another workspace.
unset PYTHONPATH AMENT_PREFIX_PATH CMAKE_PREFIX_PATH COLCON_PREFIX_PATH PYTHONHOME
export PATH="$VENV/bin:$PATH"
export VIRTUAL_ENV="$VENV"
export PYTHONNOUSERSITE=1
# Importing rclpy (done in the check below) must never reach past this host.
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"

mkdir -p "$WS"
exec 9>"$WS/.lock"
flock 9

source_hash() {
  {
    (cd "$REPO/msgs" && find "${PKGS[@]}" -type f ! -name '*.pyc' -print0 | LC_ALL=C sort -z | xargs -0 sha256sum)
    sha256sum <"${BASH_SOURCE[0]}"
    sha256sum <"$REPO/scripts/cmake/wheel_imported_targets.cmake"
    "$PY" -c 'import sys; print(sys.version, sys.prefix)'
    uname -m
    # The generators, runtimes and numpy the build compiled against.
    (cd "$SITE" && ls -d ros_*.dist-info numpy-*.dist-info 2>/dev/null | LC_ALL=C sort) || true
  } | sha256sum | cut -d' ' -f1
}

installed_ok() {
  local pkg
  for pkg in "${PKGS[@]}"; do
    [[ -f "$VENV/lib/lib${pkg}__rosidl_typesupport_fastrtps_c.so" ]] || return 1
    [[ -f "$VENV/share/ament_index/resource_index/packages/$pkg" ]] || return 1
  done
  # Import and serialize in a fresh interpreter: proves the Python package and
  # the type-support libraries load (rclpy is imported, no node is created).
  "$PY" - <<'EOF' >/dev/null 2>&1 || return 1
from rclpy.serialization import deserialize_message, serialize_message
from baxter_core_msgs.msg import JointCommand
msg = JointCommand(mode=JointCommand.TORQUE_MODE, command=[1.5], names=["right_s0"])
assert deserialize_message(serialize_message(msg), JointCommand) == msg
from baxter_core_msgs.srv import SolvePositionIK
from control_msgs.action import FollowJointTrajectory
from tf2_msgs.msg import TFMessage
from baxter_dac_msgs.msg import ControlStep
step = ControlStep(name=["right_s0"], k1=[2.0], supervisor=ControlStep.HOLD)
assert deserialize_message(serialize_message(step), ControlStep) == step
goal = FollowJointTrajectory.Goal()
goal.trajectory.joint_names = ["right_s0"]
assert deserialize_message(serialize_message(goal), FollowJointTrajectory.Goal) == goal
EOF
}

HASH="$(source_hash)"
if [[ -f "$STAMP" && "$(cat "$STAMP")" == "$HASH" ]] && installed_ok; then
  log "${PKGS[*]} up to date in $VENV"
  exit 0
fi

# ---- tools ------------------------------------------------------------------
# `command -v` also prints a non-executable file when no executable one exists,
# so check the execute bit (colcon's shutil.which does).
have() { local p; p="$(command -v "$1" 2>/dev/null)" && [[ -x "$p" ]]; }
if ! have cmake; then
  CMAKE_REQ="$(grep -iE '^[[:space:]]*cmake[[:space:]]*==' "$REPO/requirements.txt" 2>/dev/null | head -n1 | tr -d '[:space:]' || true)"
  CMAKE_REQ="${CMAKE_REQ:-cmake==3.31.10}"
  log "cmake not found: installing $CMAKE_REQ into $VENV"
  "$PY" -m pip install --disable-pip-version-check -q "$CMAKE_REQ"
  hash -r
  have cmake || die "cmake still not found after installing $CMAKE_REQ"
fi
for tool in cc c++ make; do
  have "$tool" || die "'$tool' not found: install a C/C++ tool chain (Debian: apt-get install build-essential)"
done
PY_INC="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
[[ -f "$PY_INC/Python.h" ]] || die "Python.h not found in '$PY_INC': install the Python development headers"
"$PY" -c 'import numpy' 2>/dev/null || die "numpy is not installed in $VENV (pip install -r requirements.txt)"

# Interface-build packages that must come from requirements.txt.  Several are
# missing from the dependency metadata of the ros-jazzy-* wheels.
missing=()
for dep in ament_cmake ament_cmake_include_directories ament_cmake_ros ament_cmake_gmock \
           ament_cmake_gtest ament_cmake_pytest python_cmake_module \
           rosidl_default_generators rosidl_core_generators rosidl_default_runtime; do
  [[ -d "$VENV/share/$dep" ]] || missing+=("ros-jazzy-${dep//_/-}")
done
[[ -x "$VENV/bin/colcon" ]] || missing+=("colcon-core colcon-ros colcon-cmake")
((${#missing[@]} == 0)) || die "missing in $VENV: ${missing[*]} (pip install -r $REPO/requirements.txt)"

# ---- clean previous output -----------------------------------------------------
rm -f "$STAMP"
for PKG in "${PKGS[@]}"; do
  MANIFEST="$WS/build/$PKG/install_manifest.txt"
  [[ -f "$MANIFEST" ]] || continue
  # Remove what the previous build installed into the venv (a message may have
  # been removed or renamed); only paths inside the venv are touched.
  while IFS= read -r f; do
    if [[ "$f" == "$VENV/"* && "$f" != *..* ]]; then rm -f -- "$f"; fi
  done <"$MANIFEST"
  rm -rf "${SITE:?}/$PKG" "$SITE/$PKG"-*.egg-info
done
rm -rf "$WS/src" "$WS/build" "$WS/log"

# ---- build ----------------------------------------------------------------------
mkdir -p "$WS/src"
for PKG in "${PKGS[@]}"; do
  cp -a "$REPO/msgs/$PKG" "$WS/src/$PKG"
  rm -f "$WS/src/$PKG/COLCON_IGNORE"
done
log "building ${PKGS[*]} into $VENV (log: $BUILD_LOG)"
start=$SECONDS
if ! (
  cd "$WS"
  AMENT_PREFIX_PATH="$VENV" CMAKE_PREFIX_PATH="$VENV" \
    "$VENV/bin/colcon" --log-base "$WS/log" build \
    --base-paths "$WS/src" \
    --build-base "$WS/build" \
    --install-base "$VENV" \
    --merge-install \
    --event-handlers console_direct+ \
    --cmake-args \
      -DCMAKE_BUILD_TYPE=Release \
      -DBUILD_TESTING=OFF \
      "-DCMAKE_PROJECT_INCLUDE=$REPO/scripts/cmake/wheel_imported_targets.cmake" \
      "-DPython3_EXECUTABLE=$PY" \
      "-DPYTHON_EXECUTABLE=$PY"
) >"$BUILD_LOG" 2>&1; then
  tail -n 60 "$BUILD_LOG" >&2
  die "colcon build failed (full log: $BUILD_LOG)"
fi
log "built in $((SECONDS - start)) s"

installed_ok || die "build finished but importing or serializing the interfaces fails (log: $BUILD_LOG)"
for PKG in "${PKGS[@]}"; do
  AMENT_PREFIX_PATH="$VENV" "$PY" -c \
    "from ament_index_python.packages import get_package_share_directory as g; g('$PKG')" \
    || die "ament_index does not find $PKG with AMENT_PREFIX_PATH=$VENV"
done

echo "$HASH" >"$STAMP"
log "${PKGS[*]} installed in $VENV (AMENT_PREFIX_PATH=$VENV finds them)"
