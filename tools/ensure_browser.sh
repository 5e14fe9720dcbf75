#!/usr/bin/env bash
# Headless Chromium for tests/test_browser.py, which uses exactly /usr/bin/chromium and
# /usr/bin/chromedriver (another chromium on PATH does not count) and fails, never skips,
# without them. They are Debian's packages chromium and chromium-driver: installed here with
# apt-get when running as root; otherwise this stops and names them. `make test` runs this
# first (and .ci/run runs `make test`), so the setup lives in this one place.
set -euo pipefail

PACKAGES="chromium chromium-driver"

if [ -x /usr/bin/chromium ] && [ -x /usr/bin/chromedriver ]; then
    exit 0
fi
if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
    echo "tools/ensure_browser.sh: the browser tests need /usr/bin/chromium and /usr/bin/chromedriver," >&2
    echo "  from the Debian packages: $PACKAGES. Install them as root (apt-get install -y $PACKAGES)," >&2
    echo "  or run \`make test\` as root, which installs them." >&2
    exit 1
fi
echo "tools/ensure_browser.sh: installing $PACKAGES for the browser tests" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# shellcheck disable=SC2086  # two package names, split on purpose
apt-get install -y -qq --no-install-recommends $PACKAGES >/dev/null
/usr/bin/chromium --version
/usr/bin/chromedriver --version
