#!/usr/bin/env bash
# Make sure Eigen 3.4 headers are installed (Debian: libeigen3-dev); install them when
# running as root, otherwise stop with the command to run.
set -eu
if [ -f /usr/include/eigen3/Eigen/Core ] || [ -n "${EIGEN3_INCLUDE_DIR:-}" ]; then exit 0; fi
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  echo "installing Eigen 3.4 (libeigen3-dev)"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libeigen3-dev >/dev/null
  exit 0
fi
echo "error: Eigen 3.4 headers not found. Install them with:" >&2
echo "    sudo apt-get install libeigen3-dev" >&2
exit 1
