# Sourced by the bash scripts of scripts/ (not executable): where the checkout and its catkin
# workspace are, and how to enter the workspace.
#   SPLAM_ROOT  the checkout (this file's parent folder's parent)
#   SPLAM_WS    the workspace (environment SPLAM_WS, default SPLAM_ROOT/.ws)
#   splam_read_packages         the Debian package list of scripts/debian_packages.txt, one a line
#   splam_link_workspace_src    makes SPLAM_WS/src/splam_mm (see there)
#   splam_source_workspace      sources SPLAM_WS/devel/setup.bash, or explains and fails
SPLAM_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SPLAM_WS="${SPLAM_WS:-${SPLAM_ROOT}/.ws}"
SPLAM_WS="$(cd "${SPLAM_WS}" 2>/dev/null && pwd || echo "${SPLAM_WS}")"

splam_read_packages() {
  sed -e 's/#.*//' "${SPLAM_ROOT}/scripts/debian_packages.txt" | tr -s ' \t' '\n' | sed '/^$/d'
}

# SPLAM_WS/src/splam_mm is a real folder whose entries link to the checkout's top-level entries,
# except the one holding the workspace (.ws): a plain link to the checkout would contain the
# workspace itself, and every `rosrun` (find -L over the package) would print "File system loop
# detected". Run on every setup: entries added to or removed from the checkout follow.
splam_link_workspace_src() {
  local pkg="${SPLAM_WS}/src/splam_mm" skip="" entry name
  mkdir -p "${SPLAM_WS}/src"
  case "${SPLAM_WS}/" in
    "${SPLAM_ROOT}/"*) skip="${SPLAM_WS#"${SPLAM_ROOT}/"}"; skip="${skip%%/*}" ;;
  esac
  [ -L "${pkg}" ] && rm -f "${pkg}"  # the former plain link to the checkout
  mkdir -p "${pkg}"
  for entry in "${pkg}"/* "${pkg}"/.[!.]*; do  # stale links
    [ -L "${entry}" ] || continue
    name="$(basename "${entry}")"
    if [ "${name}" = "${skip}" ] || [ ! -e "${SPLAM_ROOT}/${name}" ]; then rm -f "${entry}"; fi
  done
  for entry in "${SPLAM_ROOT}"/* "${SPLAM_ROOT}"/.[!.]*; do
    [ -e "${entry}" ] || continue
    name="$(basename "${entry}")"
    case "${name}" in "${skip}" | .git | .ws*) continue ;; esac
    [ "$(readlink "${pkg}/${name}" 2>/dev/null)" = "${entry}" ] || ln -sfn "${entry}" "${pkg}/${name}"
  done
}

splam_source_workspace() {
  if [ ! -f "${SPLAM_WS}/devel/setup.bash" ]; then
    echo "$(basename "$0"): the workspace is not built (no ${SPLAM_WS}/devel/setup.bash): run scripts/setup first" >&2
    return 1
  fi
  local had_u=0
  case "$-" in *u*) had_u=1; set +u ;; esac
  # shellcheck disable=SC1091
  source "${SPLAM_WS}/devel/setup.bash"
  [ "${had_u}" -eq 1 ] && set -u
  return 0
}
