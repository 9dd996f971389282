#!/usr/bin/env python3
"""The README's quick start, run as it stands (issue 25): the shell block between the
<!-- quickstart --> markers, in an empty directory, with the massx under test first on PATH.
Each of its commands must exit 0 and print its report, so the quick start cannot go stale.
Usage: cli_quickstart_test.py MASSX_BIN_DIR ROOT."""
import os
import re
import subprocess
import sys
import tempfile

bin_dir, root = sys.argv[1], sys.argv[2]
readme = open(os.path.join(root, "README.md")).read()
m = re.search(r"<!-- quickstart[^>]*-->\s*```sh\n(.*?)```\s*<!-- /quickstart -->", readme, re.S)
if not m:
    sys.exit("FAIL: README.md has no quick start block between the markers")
block = m.group(1)
# the block puts $PWD/build/release/bin first on PATH (the README's build); the test puts the
# build under test there instead, so that it checks this build, not another one
readme_path = 'export PATH="$PWD/build/release/bin:$PATH"'
if readme_path not in block:
    sys.exit("FAIL: the quick start no longer sets PATH as this test expects: " + readme_path)
script = "set -euo pipefail\n" + block.replace(readme_path, f'export PATH="{bin_dir}:$PATH"')
with tempfile.TemporaryDirectory() as d:
    r = subprocess.run(["bash", "-c", script], cwd=d, capture_output=True, text=True, timeout=300)
out = r.stdout
checks = [
    (r.returncode == 0, f"the block exits 0 (got {r.returncode}: {r.stderr.strip()[-300:]})"),
    ("my-pair: stop the relative drift" in out and "root 1:" in out, "solve-drift-stop finds its root"),
    ("my-pair: optimize min-dv" in out, "optimize answers"),
    (re.search(r"^retarget: ok", out, re.M) is not None, "truth --retarget re-targets"),
    ("flight 2739." in out, "the flight the README's text describes (2739 s)"),
]
for ok, what in checks:
    print(("ok   " if ok else "FAIL ") + what)
sys.exit(0 if all(ok for ok, _ in checks) else 1)
