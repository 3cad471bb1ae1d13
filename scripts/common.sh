# Sourced by scripts/demo, scripts/test and scripts/fuzz: install what is missing, configure,
# build.
# configure_and_build <build-dir> [cmake arguments...]; builds $build_target (one or more target
# names) when it is set, everything otherwise.
set -euo pipefail

repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)

configure_and_build() {
    local build_dir=$1
    shift
    "$repo_root/scripts/install-deps"
    cmake -S "$repo_root" -B "$repo_root/$build_dir" -G Ninja "$@" >/dev/null
    # shellcheck disable=SC2086
    cmake --build "$repo_root/$build_dir" --parallel "$jobs" ${build_target:+--target $build_target}
}
