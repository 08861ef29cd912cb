# Shared by quickstart.sh and check.sh: install missing Debian packages, configure and build.
# Sourced, not run. Uses: TESSERA_ROOT.

tessera_log() { printf '\033[1m==> %s\033[0m\n' "$*"; }

tessera_install_packages() {
    local list="$TESSERA_ROOT/deploy/packages.txt" missing=() pkg
    while read -r pkg; do
        [[ -z "$pkg" || "$pkg" == \#* ]] && continue
        dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || missing+=("$pkg")
    done < "$list"
    if [ ${#missing[@]} -eq 0 ]; then
        tessera_log "all $(grep -cvE '^(#|$)' "$list") Debian packages present"
        return 0
    fi
    tessera_log "installing ${#missing[@]} missing Debian packages: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

tessera_build() {
    local jobs="${TESSERA_JOBS:-$(nproc)}"
    tessera_log "configuring and building (release) in build/ with $jobs jobs"
    cmake --preset "${TESSERA_PRESET:-release}" -S "$TESSERA_ROOT" >/dev/null
    cmake --build "$TESSERA_ROOT/build" -j "$jobs"
}
