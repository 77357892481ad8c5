#!/usr/bin/env bash
# Real-browser check of mmauv HTML reports:
#   tests/browser/run.sh [--out SCREENSHOT_DIR] report.html [report.html ...]
# Installs Debian's chromium with apt-get when it is missing (never a browser download of
# Playwright's own) and the pinned npm packages (npm ci), then runs check_report.mjs.
# Exit status: that of the check (0 all passed, 1 a check failed, 2 bad usage), or 77 when
# chromium cannot be installed here, after printing "SKIPPED: chromium could not be installed:
# <reason>" -- CI should report 77 as a skip, never as a pass.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
CHROMIUM="${CHROMIUM:-/usr/bin/chromium}"

if [ "$#" -eq 0 ]; then
  echo "usage: $0 [--out SCREENSHOT_DIR] report.html [report.html ...]" >&2
  exit 2
fi

skip() {
  echo "SKIPPED: chromium could not be installed: $*"
  exit 77
}

if ! [ -x "$CHROMIUM" ]; then
  command -v apt-get >/dev/null 2>&1 || skip "no $CHROMIUM and no apt-get on this machine"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 || skip "no $CHROMIUM, and apt-get needs root (no sudo)"
    sudo="sudo -n"
  fi
  echo "installing chromium with apt-get"
  log="$(mktemp)"
  if ! { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium; } >"$log" 2>&1; then
    reason="$(grep -E 'E:|error' "$log" | tail -n 2 | tr '\n' ' ')"
    rm -f "$log"
    skip "apt-get install chromium failed: ${reason:-see apt-get output}"
  fi
  rm -f "$log"
  [ -x "$CHROMIUM" ] || skip "apt-get installed chromium but $CHROMIUM is missing"
fi
"$CHROMIUM" --version 2>/dev/null | grep -i chromium || skip "$CHROMIUM does not run"

command -v node >/dev/null 2>&1 || { echo "FAILED: node is not installed" >&2; exit 1; }
command -v npm >/dev/null 2>&1 || { echo "FAILED: npm is not installed" >&2; exit 1; }
# playwright-core never downloads a browser; the variable only makes that explicit.
(cd "$here" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)

export CHROMIUM
exec node "$here/check_report.mjs" "$@"
