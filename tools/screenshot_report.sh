#!/usr/bin/env bash
# Renders a report's index.html with headless Chromium into a PNG, to look at a report as a
# reader sees it.
#   tools/screenshot_report.sh REPORT_DIR OUT.png [WIDTH,HEIGHT]
# Needs Debian's chromium (apt-get install -y chromium). WIDTH,HEIGHT defaults to 1280,2400.
set -euo pipefail

if [[ $# -lt 2 || $# -gt 3 ]]; then
    echo "usage: $0 REPORT_DIR OUT.png [WIDTH,HEIGHT]" >&2
    exit 2
fi
report_dir=$1
out=$2
size=${3:-1280,2400}

page="$(cd "$report_dir" && pwd)/index.html"
if [[ ! -f "$page" ]]; then
    echo "$0: no index.html in $report_dir" >&2
    exit 1
fi
browser=$(command -v chromium || command -v chromium-browser || true)
if [[ -z "$browser" ]]; then
    echo "$0: chromium is not installed (apt-get install -y chromium)" >&2
    exit 1
fi
out_abs="$(cd "$(dirname "$out")" && pwd)/$(basename "$out")"
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT

"$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --hide-scrollbars --user-data-dir="$profile" --screenshot="$out_abs" \
    --window-size="$size" "file://$page" 2>/dev/null
test -s "$out_abs"
echo "$out_abs"
