#!/usr/bin/env bash
# The HTML report in a real browser (label `browser`): the smoke sweep, `rfeps report --html`, then
# headless Chromium opens report.html#selftest from file://; the page's own check (batch/report_html.h)
# writes what the rendered DOM holds: every image loaded with a non-zero natural size, the tables and
# plots, one gallery card per case, and each model filter showing exactly that model's cases.
# Optionally writes a screenshot of the report (third argument).
# Usage: browser_report.sh PATH_TO_RFEPS SOURCE_DIR WORK_DIR [SCREENSHOT.png]
set -euo pipefail
rfeps="$1"; src="$2"; work="$3"; shot="${4:-}"
fail() { echo "FAIL: $*" >&2; exit 1; }
browser="$(command -v chromium || command -v chromium-browser || true)"
[ -n "$browser" ] || fail "no chromium (scripts/setup.sh installs Debian's chromium package)"
rm -rf "$work"; mkdir -p "$work"
"$rfeps" batch --manifest "$src/configs/datasets/smoke.json" --config "$src/configs/experiments/smoke.json" \
    --out "$work/sweep" --jobs 2 > "$work/batch.log"
"$rfeps" report "$work/sweep" --html > /dev/null
[ -s "$work/sweep/report.html" ] || fail "no report.html"
flags=(--headless --no-sandbox --disable-gpu --disable-dev-shm-usage --hide-scrollbars --virtual-time-budget=10000)
"$browser" "${flags[@]}" --dump-dom "file://$work/sweep/report.html#selftest" > "$work/dom.html" 2> "$work/chromium.log" \
    || fail "chromium failed: $(tail -3 "$work/chromium.log")"
python3 - "$work/dom.html" "$work/sweep" <<'PY' || fail "the rendered report is not what it should be"
import glob, json, re, sys
dom = open(sys.argv[1]).read()
m = re.search(r"RFEPS-SELFTEST (\{.*?\})</pre>", dom)
assert m, "no self-test result in the rendered DOM"
r = json.loads(m.group(1))
cases = glob.glob(sys.argv[2] + "/**/case.json", recursive=True)
previews = glob.glob(sys.argv[2] + "/**/preview.png", recursive=True)
print("selftest:", r)
assert r["cards"] == len(cases) > 0, (r, len(cases))
assert r["images"] == len(previews) > 0 and r["loaded"] == r["images"], r
assert r["tables"] >= 5 and r["plots"] == 5, r
assert len(r["filters"]) >= 2, r
for f in r["filters"]:
    assert f["shown"] == f["expected"] and 0 < f["shown"] < r["cards"], f
assert r["all_shown"] == r["cards"], r
# The reconstruction table has the ceiling row and one row per method and noise level.
summary = json.load(open(sys.argv[2] + "/summary.json"))
rows = [v for k, v in r["table_rows"].items() if k.startswith("Reconstruction (CD")]
expected = 1 + len(summary["noise_levels"]) * len({c.split("/")[-1] for c in map(lambda p: json.load(open(p))["id"], cases)})
assert rows == [expected], (r["table_rows"], expected)
PY
if [ -n "$shot" ]; then
  "$browser" "${flags[@]}" --window-size=1280,2200 --screenshot="$shot" "file://$work/sweep/report.html" 2>> "$work/chromium.log"
  [ -s "$shot" ] || fail "no screenshot"
fi
echo "browser_report: ok"
