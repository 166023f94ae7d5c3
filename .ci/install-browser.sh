#!/usr/bin/env bash
# Install headless Debian Chromium for the report's browser test (tests marked `browser`).
# Does nothing when /usr/bin/chromium is already there. Needs root (apt-get).
set -euo pipefail
if [ -x /usr/bin/chromium ]; then
    echo "chromium present: $(/usr/bin/chromium --version 2>/dev/null || echo unknown version)"
    exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update
apt-get install -y --no-install-recommends chromium chromium-driver
/usr/bin/chromium --version
