# Sourced by the end-to-end CLI tests (tests/*/cli_*.sh, called as `cli_X.sh PATH_TO_RFEPS`):
# strict mode, $rfeps from the first argument, a scratch folder removed on exit as the working
# directory, and fail() to stop with a message.
set -euo pipefail
rfeps="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
cd "$dir"
fail() { echo "FAIL: $*" >&2; exit 1; }
