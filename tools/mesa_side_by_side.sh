#!/usr/bin/env bash
# tools/mesa_side_by_side.sh: runs raystack on Debian bookworm-backports' Mesa (25.x lavapipe) next to the
# system's Mesa (Debian 12: 22.3), without installing anything and without touching the apt sources or the
# system driver. The backports .debs are fetched with a private apt configuration (its own sources list,
# package lists and cache) and unpacked with `dpkg -x` into one folder; the Vulkan loader is pointed at a
# copy of its lavapipe ICD json whose library_path is absolute.
#
#   tools/mesa_side_by_side.sh fetch             fetch and unpack the backports driver (once; idempotent)
#   tools/mesa_side_by_side.sh env               print the environment that selects it (for `eval`)
#   tools/mesa_side_by_side.sh run CMD [ARG...]  run CMD on the backports lavapipe
#   tools/mesa_side_by_side.sh system CMD ...    run CMD on the system lavapipe (same pinning, other driver)
#   tools/mesa_side_by_side.sh both CMD ...      run CMD on the system lavapipe, then on the backports one,
#                                                back to back; `{mesa}` in an argument becomes system or
#                                                backports (e.g. --json bench-{mesa}.json)
#
# Options before the command:
#   --dir DIR   where the driver is unpacked (default $RAYSTACK_MESA_DIR, else build/mesa-backports)
#
# Both runs pin the loader to one driver (VK_DRIVER_FILES, and VK_ICD_FILENAMES for loaders before 1.3.207),
# so that `raystack` picks lavapipe on either Mesa even where a GPU driver is installed too.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dir=${RAYSTACK_MESA_DIR:-$root/build/mesa-backports}
while [[ $# -gt 0 ]]; do
    case "$1" in
        --dir) dir=$2; shift 2 ;;
        *) break ;;
    esac
done
usage() { sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 2; }
[[ $# -gt 0 ]] || usage
action=$1
shift

arch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
libdir=$dir/root/usr/lib/$arch
icd=$dir/lvp_icd.json
system_icd=$(ls /usr/share/vulkan/icd.d/lvp_icd.*.json /usr/share/vulkan/icd.d/lvp_icd.json 2>/dev/null | head -n 1 || true)

die() { echo "mesa_side_by_side: $*" >&2; exit 1; }

apt_options() {
    local opts=(-o "Dir::Etc::SourceList=$dir/apt/sources.list" -o "Dir::Etc::SourceParts=$dir/apt/parts"
                -o "Dir::State::Lists=$dir/apt/lists" -o "Dir::Cache=$dir/apt/cache" -o Debug::NoLocking=1)
    # apt drops to the _apt user for downloads, which cannot write into a root-owned private folder.
    [[ $(id -u) -ne 0 ]] || opts+=(-o APT::Sandbox::User=root)
    printf '%s\n' "${opts[@]}"
}

fetch() {
    [[ -f $icd && -f $libdir/libvulkan_lvp.so ]] && return 0
    command -v apt-get >/dev/null && command -v dpkg >/dev/null || die "needs apt-get and dpkg (a Debian system)"
    local codename
    codename=$(. /etc/os-release && echo "${VERSION_CODENAME:-}")
    [[ -n $codename ]] || die "no VERSION_CODENAME in /etc/os-release"
    # The mirror the machine already uses, with the backports suite.
    local uri
    uri=$(grep -hE '^\s*URIs:' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -n 1 | awk '{print $2}' || true)
    [[ -n $uri ]] || uri=$(grep -hE '^deb ' /etc/apt/sources.list 2>/dev/null | head -n 1 | awk '{print $2}' || true)
    [[ -n $uri ]] || die "no Debian mirror found in /etc/apt/sources.list{,.d}"
    mkdir -p "$dir/apt/lists/partial" "$dir/apt/cache/archives/partial" "$dir/apt/parts" "$dir/debs" "$dir/root"
    local keyring=/usr/share/keyrings/debian-archive-keyring.gpg
    echo "deb [signed-by=$keyring] $uri ${codename}-backports main" > "$dir/apt/sources.list"
    mapfile -t opts < <(apt_options)
    echo "mesa_side_by_side: fetching mesa-vulkan-drivers from ${codename}-backports ($uri) into $dir" >&2
    apt-get "${opts[@]}" -qq update || die "apt-get update of ${codename}-backports failed"

    # The driver, and every dependency whose installed version is older than it asks for (libdrm2 for
    # Mesa 25.0 on bookworm); a dependency that is not installed at all must come from the system.
    local depends packages=(mesa-vulkan-drivers)
    depends=$(apt-cache "${opts[@]}" show "mesa-vulkan-drivers/${codename}-backports" 2>/dev/null |
              sed -n 's/^Depends: //p' | head -n 1)
    [[ -n $depends ]] || die "mesa-vulkan-drivers is not in ${codename}-backports"
    local dep name op version installed
    while IFS= read -r dep; do
        dep=${dep%%|*}
        name=$(sed -E 's/^\s*([^ (:]+).*/\1/' <<<"$dep")
        op=$(sed -nE 's/.*\(([<>=]+) ([^)]+)\).*/\1/p' <<<"$dep")
        version=$(sed -nE 's/.*\(([<>=]+) ([^)]+)\).*/\2/p' <<<"$dep")
        installed=$(dpkg-query -W -f='${Version}' "$name" 2>/dev/null || true)
        [[ -n $installed ]] || die "the backports driver needs $name, which is not installed (apt-get install $name)"
        if [[ -n $op ]] && ! dpkg --compare-versions "$installed" "$op" "$version"; then
            packages+=("$name")
        fi
    done < <(tr ',' '\n' <<<"$depends")
    # lavapipe loads none of the hardware drivers' libraries; only what libvulkan_lvp.so links matters.
    (cd "$dir/debs" && apt-get "${opts[@]}" -qq download "${packages[@]/%//${codename}-backports}") ||
        die "apt-get download ${packages[*]} from ${codename}-backports failed"
    local deb
    for deb in "$dir"/debs/*.deb; do dpkg -x "$deb" "$dir/root"; done
    [[ -f $libdir/libvulkan_lvp.so ]] || die "the backports package has no $libdir/libvulkan_lvp.so"
    local missing
    missing=$(LD_LIBRARY_PATH=$libdir ldd "$libdir/libvulkan_lvp.so" | grep 'not found' || true)
    [[ -z $missing ]] || die "libvulkan_lvp.so cannot find: $missing"
    # The package's json names the library without a path, which would load the system's lavapipe.
    local json
    json=$(ls "$dir"/root/usr/share/vulkan/icd.d/lvp_icd*.json | head -n 1)
    sed -E "s#\"library_path\": *\"[^\"]*\"#\"library_path\": \"$libdir/libvulkan_lvp.so\"#" "$json" > "$icd"
    echo "mesa_side_by_side: unpacked $(dpkg-deb -f "$dir"/debs/mesa-vulkan-drivers_*.deb Version) (${packages[*]})" >&2
}

backports_env() {
    # libdrm and the driver come from the folder; everything else (libLLVM, libxcb, ...) from the system.
    echo "export VK_DRIVER_FILES=$icd VK_ICD_FILENAMES=$icd LD_LIBRARY_PATH=$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
}

run_on() { # which command...
    local which=$1
    shift
    local args=() a
    for a in "$@"; do args+=("${a//\{mesa\}/$which}"); done
    if [[ $which == backports ]]; then
        fetch
        ( eval "$(backports_env)"; "${args[@]}" )
    else
        [[ -n $system_icd ]] || die "no system lavapipe (/usr/share/vulkan/icd.d/lvp_icd*.json; apt-get install mesa-vulkan-drivers)"
        ( export VK_DRIVER_FILES=$system_icd VK_ICD_FILENAMES=$system_icd; "${args[@]}" )
    fi
}

case "$action" in
    fetch) fetch ;;
    env) fetch; backports_env ;;
    run) [[ $# -gt 0 ]] || usage; run_on backports "$@" ;;
    system) [[ $# -gt 0 ]] || usage; run_on system "$@" ;;
    both)
        [[ $# -gt 0 ]] || usage
        fetch
        status=0
        for which in system backports; do
            echo "mesa_side_by_side: == $which Mesa ==" >&2
            run_on "$which" "$@" || status=$?
        done
        exit $status
        ;;
    *) usage ;;
esac
