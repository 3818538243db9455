#!/usr/bin/env bash
# Installs the `sdm` package (Brogliato's C implementation of Kanerva's SDM, GPLv2)
# into the venv for the side-by-side Kanerva bench. Its extension links OpenCL and
# libbsd, so Debian's -dev packages come first (needs root). On failure it says
# why and exits 0: the bench then reports the comparison as skipped, with the reason.
set -u
VENV=${VENV:-.venv}
if "$VENV/bin/python" -c "import sdm" 2>/dev/null; then exit 0; fi
if ! dpkg -s ocl-icd-opencl-dev opencl-headers libbsd-dev >/dev/null 2>&1; then
  if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null; then
    echo "install_sdm: not root or no apt-get: cannot install ocl-icd-opencl-dev opencl-headers libbsd-dev; sdm skipped"
    exit 0
  fi
  apt-get install -y -q ocl-icd-opencl-dev opencl-headers libbsd-dev >/dev/null 2>&1 \
    || { apt-get update -q >/dev/null 2>&1 && apt-get install -y -q ocl-icd-opencl-dev opencl-headers libbsd-dev >/dev/null 2>&1; } \
    || { echo "install_sdm: apt-get failed; sdm skipped"; exit 0; }
fi
"$VENV/bin/pip" install --quiet "sdm==1.6.0" || echo "install_sdm: pip install sdm==1.6.0 failed; sdm skipped"
exit 0
