"""What the CLI test scripts share: the massx binary and the source root from their command
line (MASSX ROOT), running massx, and counting checks. Each script ends with finish()."""
import subprocess
import sys

MASSX, ROOT = sys.argv[1], sys.argv[2]
failures = []


def run(*args):
    return subprocess.run([MASSX, *map(str, args)], capture_output=True, text=True)


def check(ok, what):
    if not ok:
        failures.append(what)
    print(("ok   " if ok else "FAIL ") + what)


def finish():
    """Lists the failed checks and exits 1 when there is any."""
    for f in failures:
        print("FAILED:", f)
    print(f"{len(failures)} failure(s)")
    sys.exit(1 if failures else 0)
