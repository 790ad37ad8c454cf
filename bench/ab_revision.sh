# Sourced by the A/B benchmarks (engine_ab.sh, pipeline.sh) with their arguments: prints the
# caller's header (its lines 2-14) and exits 2 without REV; otherwise sets rev, root (the
# repository), sha (REV's short commit) and base (${AB_DIR:-root/build-ab}/sha, git-ignored)
# and shifts REV off the arguments.
if [ $# -lt 1 ]; then
  sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
rev=$1
shift
root=$(git rev-parse --show-toplevel)
sha=$(git -C "$root" rev-parse --short "$rev^{commit}")
base=${AB_DIR:-$root/build-ab}/$sha
