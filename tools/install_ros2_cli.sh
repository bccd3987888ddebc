#!/usr/bin/env bash
# Install the ROS 2 Jazzy command line and launch system (ros2 launch, run, pkg, topic, node,
# param, service, interface, lifecycle) into the venv that tools/setup.sh made, for machines
# without ROS 2 from apt: the Jazzy wheels on the package index have rclpy and the messages but
# no `ros2` and no launch.
#
#   bash tools/install_ros2_cli.sh                  # from ../shared/ros2-cli/wheels
#   bash tools/install_ros2_cli.sh --wheels DIR     # from another folder of those wheels
#   bash tools/install_ros2_cli.sh --git            # from their jazzy git sources (network)
#   bash tools/install_ros2_cli.sh --git jazzy      # ... at the branch's head, not the commits
#   --venv PATH: another venv (default .venv)
#
# then: AMENT_PREFIX_PATH=$PWD/.venv .venv/bin/ros2 launch volmap_ros segmenter.launch.xml
#
# --git builds each Python package from the commits below (those the wheels of
# ../shared/ros2-cli were built from, with `pip wheel --no-deps`), or from REF. Not from git:
# composition_interfaces, a CMake message package that pip cannot build, which launch_ros
# imports at start; --git takes it from the folder of wheels where there is one, or keeps the
# one installed. Safe to re-run: pip skips what is installed at the same version.
set -euo pipefail
cd "$(dirname "$0")/.."

wheels=../shared/ros2-cli/wheels
venv=.venv
git_ref=''
from_git=false
while [ $# -gt 0 ]; do
    case "$1" in
        --wheels) wheels=${2:?--wheels needs a folder}; shift 2 ;;
        --venv) venv=${2:?--venv needs a path}; shift 2 ;;
        --git)
            from_git=true
            if [ $# -gt 1 ] && [ "${2#-}" = "$2" ]; then git_ref=$2; shift; fi
            shift ;;
        -h|--help) sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        *) echo "install_ros2_cli: unknown argument $1 (see --help)" >&2; exit 2 ;;
    esac
done

python=$venv/bin/python
if [ ! -x "$python" ]; then
    echo "install_ros2_cli: no venv at $venv: run bash tools/setup.sh first" >&2
    exit 1
fi
if ! "$python" -c 'import rclpy' 2>/dev/null; then
    echo "install_ros2_cli: $venv has no rclpy (the ROS 2 Jazzy wheels): run tools/setup.sh" >&2
    exit 1
fi

found=("$wheels"/*.whl)
if ! $from_git && [ ! -f "${found[0]}" ]; then
    echo "install_ros2_cli: no wheels in $wheels (give --wheels DIR, or --git with" \
         "network access)" >&2
    exit 1
fi

# What the packages import, from the index (their own requirements are left out: some name
# ament_index_python, which the index has as ros-jazzy-ament-index-python). First, so that the
# resolver does not check the --no-deps installs below against them.
"$python" -m pip install --quiet osrf-pycommon psutil lark netifaces pyyaml packaging

if $from_git; then
    # repository, commit (README of ../shared/ros2-cli), packages (subfolders; . for the root)
    sources=(
        "launch 09403fcebedb68dd259e9ab6b35bd8712b6596ec launch launch_xml launch_yaml"
        "launch_ros 62c56e53e86812023697fe330c83d327f54e7b18 launch_ros ros2launch"
        "ros2cli de6cd27284937044d8dff47a617581c28865210c ros2cli ros2pkg ros2run ros2topic
         ros2node ros2param ros2service ros2interface ros2lifecycle"
        "rosidl_runtime_py df2361f64ecb85f65f4bf22e804424e0f1ac4197 ."
    )
    requirements=()
    for source in "${sources[@]}"; do
        # shellcheck disable=SC2086  # the fields of one source, split on purpose
        set -- $source
        repository=$1 commit=${git_ref:-$2}
        shift 2
        for package in "$@"; do
            url="git+https://github.com/ros2/$repository@$commit"
            if [ "$package" = . ]; then
                requirements+=("$url")
            else
                requirements+=("$url#subdirectory=$package")
            fi
        done
    done
    "$python" -m pip install --quiet --no-deps "${requirements[@]}"
    composition=("$wheels"/composition_interfaces-*.whl)
    if [ -f "${composition[0]}" ]; then
        "$python" -m pip install --quiet --no-deps "${composition[@]}"
    elif ! "$python" -c 'import composition_interfaces.srv' 2>/dev/null; then
        echo "install_ros2_cli: composition_interfaces (which launch_ros imports) is neither" \
             "in $wheels nor installed; ros2 launch will not start without it" >&2
        exit 1
    fi
else
    "$python" -m pip install --quiet --no-deps "${found[@]}"
fi

if "$venv/bin/ros2" --help >/dev/null 2>&1 \
        && "$python" -c 'import launch_ros.actions, launch_xml' 2>/dev/null; then
    echo "install_ros2_cli: $venv/bin/ros2 ready (AMENT_PREFIX_PATH=$PWD/$venv $venv/bin/ros2" \
         "launch volmap_ros segmenter.launch.xml)"
else
    echo "install_ros2_cli: $venv/bin/ros2 does not start:" >&2
    "$venv/bin/ros2" --help >&2 || true
    exit 1
fi
