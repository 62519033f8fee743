#!/usr/bin/env bash
# The binding's tests as ctest runs them: installs this folder with pip into the project's virtual
# environment (made by tools/setup.sh --with-test-tools; offline, no build isolation), then runs
# pytest against the installed package and the given libcome.
# Usage: run_tests.sh VENV LIBCOME [pytest arguments...]
# Exit 77 (skipped) without the virtual environment, except under CI=true, where that fails.
set -euo pipefail
venv=$1 library=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import pytest, flit_core" 2>/dev/null
then
    echo "python binding: no virtual environment with pytest at $venv" \
        "(tools/setup.sh --with-test-tools makes it)"
    case "${CI:-}" in true | 1) exit 1 ;; *) exit 77 ;; esac
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps \
    --no-build-isolation --force-reinstall --no-index "$here"
cd "$here"  # pytest's rootdir; the tests import the installed package, not src/
COME_LIBRARY=$library COME_EXPECT_INSTALLED=1 \
    exec "$venv/bin/python" -m pytest -q -p no:cacheprovider tests "$@"
