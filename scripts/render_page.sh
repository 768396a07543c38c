#!/usr/bin/env bash
# Headless screenshot of an exported page (software WebGL, virtual time).
# Usage: scripts/render_page.sh PAGE.html OUT.png [TIME_MS=3000] [W,H=800,600]
# Two different TIME_MS give two instants of the page's animation. Set $CHROMIUM to pick a browser.
set -euo pipefail
if [ "$#" -lt 2 ]; then
  echo "usage: $0 PAGE.html OUT.png [TIME_MS] [W,H]" >&2
  exit 2
fi
PAGE=$(realpath "$1"); OUT=$(realpath -m "$2")
cd "$(dirname "$0")/.." >/dev/null
exec python -m coop_common.meshcat.browser "$PAGE" "$OUT" --time-ms "${3:-3000}" --size "${4:-800,600}"
