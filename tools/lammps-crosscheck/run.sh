#!/bin/sh
# demlab against LAMMPS' bpm/rotational on the same spheres, bonds, law and loading:
#   LMP_BIN=… DEMLAB=… SPHERES=2000 OUT=dir tools/lammps-crosscheck/run.sh
# ends with `crosscheck: elastic X % peak Y % broken Z %` (docs/laws.md); REPEATS=K runs each case K times.
set -e
exec python3 "$(dirname "$0")/crosscheck.py" "$@"
