#!/usr/bin/env python3
"""The designer's workflow (issue 25): inputs a new user writes, through the CLI.

Usage: cli_workflow_test.py MASSX ROOT. Each check compares two ways of saying the same thing
(an altitude and the radius it means; 1e3 and 1000 for an integer option) or the words of a
message; expected values come from the definitions (R_E = 6378136.3 m), not from massx.
"""
import json
import os
import subprocess
import tempfile

from cli_util import MASSX, ROOT, check, failures, finish, run  # noqa: E402
R_E = 6378136.3



base = json.load(open(os.path.join(ROOT, "configs", "paper-2.1-iss.json")))
with tempfile.TemporaryDirectory() as d:
    def scenario(orbit, name):
        s = json.loads(json.dumps(base))
        s["orbit"] = orbit
        path = os.path.join(d, name)
        json.dump(s, open(path, "w"))
        return path

    # an altitude is the radius R_E + altitude: the same answers, to the bit
    alt = scenario({"altitude": 550000, "inclination_deg": 97.6}, "alt.json")
    rad = scenario({"radius": R_E + 550000, "inclination_deg": 97.6}, "rad.json")
    for sub in (["solve-drift-stop"], ["optimize", "min-dv"], ["truth", "--plan", "drift-stop"]):
        a = run(*sub[:1], *(sub[1:] if sub[0] == "optimize" else []), alt, *([] if sub[0] == "optimize" else sub[1:]), "--json")
        r = run(*sub[:1], *(sub[1:] if sub[0] == "optimize" else []), rad, *([] if sub[0] == "optimize" else sub[1:]), "--json")
        ja, jr = json.loads(a.stdout), json.loads(r.stdout)
        ja.pop("scenario", None), jr.pop("scenario", None)
        check(a.returncode == r.returncode == 0 and ja == jr, f"{sub[0]}: orbit.altitude 550 km == radius R_E + 550 km")
    # an altitude given as radius gets the hint, with the radius it means
    c = run("exchange", scenario({"radius": 550000}, "r550.json"))
    check(c.returncode == 2 and "looks like an altitude: radius = R_E + altitude = 6928136.3 m" in c.stderr
          and "kilometres" not in c.stderr, "radius 550000 is hinted as an altitude, not kilometres")
    c = run("exchange", scenario({"radius": 6878}, "r6878.json"))
    check(c.returncode == 2 and "looks like kilometres" in c.stderr, "radius 6878 is still hinted as kilometres")
    # inclination in radians: a warning that says what it would be in degrees
    c = run("exchange", scenario({"altitude": 550000, "inclination_deg": 1.7034}, "irad.json"))
    check(c.returncode == 0 and "if that was radians, it is 97.6°" in c.stderr, "inclination 1.7034 warns of radians")
    c = run("exchange", scenario({"altitude": 550000, "inclination_deg": 97.6}, "ideg.json"))
    check("radians" not in c.stderr, "inclination 97.6 gives no radians warning")

# integer options accept an integral float, as the README writes them; a fraction is refused
cfg = os.path.join(ROOT, "configs", "paper-3.json")
a = run("error-budget", cfg, "--samples", "1e3", "--threads", "1", "--json")
b = run("error-budget", cfg, "--samples", "1000", "--threads", "1", "--json")
check(a.returncode == 0 and a.stdout == b.stdout, "--samples 1e3 == --samples 1000")
c = run("error-budget", cfg, "--samples", "1.5")
check(c.returncode == 2 and "--samples: must be an integer, got 1.5" in c.stderr, "--samples 1.5 is refused")
a = run("solve-drift-stop", os.path.join(ROOT, "configs", "paper-2.1.json"), "--roots", "2.0", "--json")
b = run("solve-drift-stop", os.path.join(ROOT, "configs", "paper-2.1.json"), "--roots", "2", "--json")
check(a.returncode == 0 and a.stdout == b.stdout, "--roots 2.0 == --roots 2")
c = run("solve-drift-stop", cfg, "--roots", "1e4")
check(c.returncode == 2 and "--roots: Value 10000 not in range 1 to 1000" in c.stderr, "--roots 1e4 states the range")
# a misspelt option gets the nearest one, as a misspelt subcommand does
c = run("truth", os.path.join(ROOT, "configs", "paper-2.1-iss.json"), "--retarge")
check(c.returncode == 2 and "did you mean --retarget?" in c.stderr, "--retarge: did you mean --retarget?")
# the help says which keys are not SI
c = run("--help")
check("keys ending in" in c.stdout and "_deg are degrees" in c.stdout and "altitude" in c.stdout, "--help states the degree keys")
# one root: "until 1 root is found"
s = json.load(open(os.path.join(ROOT, "configs", "paper-2.1.json")))
s.pop("search")  # the default window: "until N roots are found"
with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
    json.dump(s, f)
c = run("solve-drift-stop", f.name, "--roots", "1")
check("until 1 root is found" in c.stdout and "root are" not in c.stdout, "one root, singular")
c = run("solve-drift-stop", f.name, "--roots", "2")
check("until 2 roots are found" in c.stdout, "two roots, plural")
os.unlink(f.name)

# the error budget's coefficients are named, with their equation and units
c = run("error-budget", cfg, "--samples", "10", "--threads", "1")
check("|miss|^2 w^2 = A ex^2 + B ey^2 + C ez^2 + 2D ex ez" in c.stdout and "dimensionless A =" in c.stdout,
      "error-budget names A, B, C, D")
# --safety-revs' help says the bound min_separation puts on it
c = run("optimize", "--help")
check("with search.min_separation, optimize holds it over at most 100" in " ".join(c.stdout.split()),
      "--safety-revs help states min_separation's limit")

# a relative orbit, as propagate prints it, given back as the body: the same state (1e-9 m)
for name in ("paper-2.1.json", "paper-3.json", "campaign-keep.json"):
    path = os.path.join(ROOT, "configs", name)
    for body in ("thrower", "catcher"):
        p1 = json.loads(run("propagate", path, "--body", body, "--json").stdout)
        s = json.load(open(path))
        s[body] = {k: v for k, v in s.get(body, {}).items() if k not in ("position", "velocity")}
        s[body]["relative_orbit"] = p1["relative_orbit"]
        if body == "catcher" and "mass" not in s[body]:
            s[body]["mass"] = json.load(open(path))["thrower"]["mass"]
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump(s, f)
        p2 = json.loads(run("propagate", f.name, "--body", body, "--json").stdout)
        os.unlink(f.name)
        worst = max(abs(a - b) for s1, s2 in zip(p1["states"], p2["states"])
                    for k in ("position", "velocity") for a, b in zip(s1[k], s2[k]))
        check(len(p1["states"]) == len(p2["states"]) and worst < 1e-9,
              f"{name} {body}: relative_orbit reproduces the state (worst {worst:.1e})")
c = run("exchange", os.path.join(ROOT, "tests", "data", "bad", "relative_orbit_and_position.json"))
check(c.returncode == 2 and "either \"relative_orbit\" or \"position\"" in c.stderr, "relative_orbit with position is refused")

# a reshape that cannot be met says what its closest sequence reaches, and why one exchange was
# not searched for an exact answer (issue 25, item 7)
s = json.load(open(os.path.join(ROOT, "configs", "campaign-reshape.json")))
s["campaign"]["target"] = {"A": 50, "B": 20}
s["campaign"]["max_exchanges"] = 1
with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
    json.dump(s, f)
c = run("campaign", f.name)
os.unlink(f.name)
check(c.returncode == 1 and "the closest found ends at A = " in c.stdout and "drift" in c.stdout.split("ends at")[-1]
      and "(target A = 50 m, B = 20 m, no drift)" in c.stdout, "an unmet reshape gives what the closest reaches")
check("2 free times cannot meet 3 conditions; searched only for the closest sequence" in c.stdout
      and "not tried" not in c.stdout, "one exchange: the note says it was searched for the closest only")

# the miss ellipsoid's axes have directions, the JSON's, in the scenario's frame (issue 25, item 10)
import re
eb = os.path.join(ROOT, "configs", "paper-2.1.json")
t = run("error-budget", eb, "--plan", "drift-stop", "--samples", "1000").stdout
j = json.loads(run("error-budget", eb, "--plan", "drift-stop", "--samples", "1000", "--json").stdout)
m = re.search(r"miss ellipsoid \(1 sigma, axes in the paper frame\): (.*) m along \((.*)\), (.*) m along \((.*)\), "
              r"(.*) m along \((.*)\)", t)
el = j["velocity"]["miss_ellipsoid"]
ok = m is not None
if ok:
    for i in range(3):
        sig, ax = float(m[1 + 2 * i]), [float(x) for x in m[2 + 2 * i].split(",")]
        ok = ok and abs(sig - el["sigma"][i]) <= 1e-5 * el["sigma"][0] and all(
            abs(a - b) <= 1e-4 for a, b in zip(ax, el["axes"][i]))
check(ok, "error-budget text: the miss ellipsoid's axes with their directions, as the JSON's")

# a long Monte Carlo shows its progress at a terminal, and nothing elsewhere (issue 25, item 10)
import pty


def at_a_terminal(*args):
    """Runs massx with standard error on a pseudo-terminal: its exit code, stdout and what the
    terminal received; None where this machine has no pseudo-terminal."""
    try:
        mfd, sfd = pty.openpty()
    except OSError as e:
        print(f"skip: no pseudo-terminal here ({e})")
        return None
    proc = subprocess.Popen([MASSX, *args], stdout=subprocess.PIPE, stderr=sfd)
    os.close(sfd)
    tty = b""
    while True:
        try:
            chunk = os.read(mfd, 4096)
        except OSError:  # the child closed its end
            break
        if not chunk:
            break
        tty += chunk
    out = proc.stdout.read()
    proc.wait()
    os.close(mfd)
    return proc.returncode, out, tty


r = at_a_terminal("error-budget", cfg, "--samples", "1e7", "--threads", "1")
if r is not None:
    check(r[0] == 0 and b"Monte Carlo, 10000000 of 10000000 samples" in r[2] and b"Monte Carlo" in r[1],
          "error-budget --samples 1e7 at a terminal shows its progress")
c = run("error-budget", cfg, "--samples", "1e7", "--threads", "1")
check(c.returncode == 0 and "samples   " not in c.stderr, "error-budget not at a terminal shows none")

finish()
