#!/usr/bin/env bash
# Print the path of a Python >= 3.12 interpreter: first one on PATH, then the newest
# 3.12/3.13 under pyenv. Exits 1 with a hint when none is found.
set -u
ok() { "$1" -c 'import sys; sys.exit(0 if (3, 12) <= sys.version_info[:2] < (3, 14) else 1)' 2>/dev/null; }
for cand in python3.12 python3.13 python3; do
  p=$(command -v "$cand" 2>/dev/null) || continue
  ok "$p" && { echo "$p"; exit 0; }
done
root=$(pyenv root 2>/dev/null || echo "${PYENV_ROOT:-$HOME/.pyenv}")
for minor in 12 13; do
  for p in $(ls -d "$root"/versions/3."$minor".*/bin/python3 2>/dev/null | sort -V -r); do
    ok "$p" && { echo "$p"; exit 0; }
  done
done
echo "error: no Python 3.12 or 3.13 found on PATH or under pyenv ($root);" \
     "install one, e.g. 'pyenv install 3.12'" >&2
exit 1
