#!/usr/bin/env bash
# The browser test of the trace viewer: writes a trace page with the `deictic` binary, drives it in
# headless Chromium (Debian's chromium and chromium-driver, through Selenium in a venv) with
# check_viewer.py, and checks that the screenshots were saved.
#
# Usage: crates/cli/tests/browser/run.sh OUT_DIR [DEICTIC_BINARY]
#   OUT_DIR         where the page, the screenshots (viewer.png, viewer-step.png) and the venv go
#   DEICTIC_BINARY  default target/release/deictic
# Installs chromium, chromium-driver and python3-venv with apt-get when they are missing (as root).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:?usage: run.sh OUT_DIR [DEICTIC_BINARY]}"
bin="${2:-$here/../../../../target/release/deictic}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

missing=()
command -v chromium >/dev/null || missing+=(chromium)
command -v chromedriver >/dev/null || missing+=(chromium-driver)
/usr/bin/python3 -c "import ensurepip, venv" 2>/dev/null || missing+=(python3-venv)
if ((${#missing[@]})); then
  echo "installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi

venv="${DEICTIC_BROWSER_VENV:-$out/venv}"
if ! "$venv/bin/python" -c "import selenium" 2>/dev/null; then
  /usr/bin/python3 -m venv "$venv"
  "$venv/bin/pip" install -q --disable-pip-version-check "selenium==4.51.0"
fi

# A solved trial of the calibrated lion late in learning: several views per step, suppressions.
# The browser processes (chromium and its helpers, chromedriver) running before the test, so that
# the check after it looks only at those it started (by /proc, which needs no procps).
browser_pids() {
  local d comm
  for d in /proc/[0-9]*; do
    comm="$(cat "$d/comm" 2>/dev/null)" || continue
    if [[ "$comm" == chrom* ]]; then echo "${d#/proc/}"; fi
  done
  return 0
}
before="$(browser_pids | sort)"
# However the test ends (a failed check, or CI's timeout sending SIGTERM), the browser processes it
# started are killed on the way out; on success the check below has already found none.
started_pids() { comm -13 <(echo "$before") <(browser_pids | sort); }
trap 'kill -KILL $(started_pids) 2>/dev/null || true' EXIT
trap 'exit 143' TERM INT

page="$out/trace-lion-999.html"
"$bin" trace lion --trial 999 --html "$page"
rm -f "$out/viewer.png" "$out/viewer-step.png"
# A long trial too (a lion allowed 200 overt steps, traced at its first trial, which it does not
# solve): more ticks than the timeline shows at once, so its scrolling is checked.
long_config="$out/lion-long-trial.toml"
"$bin" run lion --dump-config | sed 's/^name = "lion"$/name = "lion-200-steps"/; s/^n_quit = 30$/n_quit = 200/; s/^max_actions = 300$/max_actions = 2000/' >"$long_config"
grep -q '^n_quit = 200$' "$long_config" || { echo "browser test: could not write $long_config" >&2; exit 1; }
long_page="$out/trace-lion-200-steps.html"
"$bin" trace "$long_config" --html "$long_page"
"$venv/bin/python" "$here/check_viewer.py" "$page" "$out" --long "$long_page" \
  --chromium "$(command -v chromium)" --chromedriver "$(command -v chromedriver)"
for png in viewer.png viewer-step.png; do
  [[ -s "$out/$png" ]] && [[ "$(head -c 8 "$out/$png" | od -An -tx1 | tr -d ' \n')" == 89504e470d0a1a0a ]] \
    || { echo "browser test: no PNG screenshot $out/$png" >&2; exit 1; }
done

# No browser process of the test may outlive it: wait a few seconds for chromium's helpers to exit
# after driver.quit(), then fail (killing them) if any is left.
left=""
for _ in $(seq 50); do
  left="$(started_pids)"
  [[ -z "$left" ]] && break
  sleep 0.1
done
if [[ -n "$left" ]]; then
  echo "browser test: processes left running: $(for p in $left; do echo -n "$p:$(cat /proc/$p/comm 2>/dev/null) "; done)" >&2
  kill $left 2>/dev/null || true
  exit 1
fi
echo "browser test: no browser process left running"
