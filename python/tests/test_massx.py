"""import massx against the massx CLI (issue 15). Run by CTest (tests/CMakeLists.txt: python.pytest).

Environment: MASSX_CLI, the massx binary of the same build; MASSX_ROOT, the source tree;
PYTHONPATH, the build's python/ folder (the extension).

1. For every file in configs/ and every subcommand (the commands of tests/cli_sweep_test.py),
   each function returns exactly what `massx ... --json` prints (parsed), or raises what its exit
   code says: NoAnswer (1, with the CLI's reason and report), InputError (2, the CLI's message).
   The sweep's rows are the CLI's rows; trajectory=True is the CLI's --trajectory file.
2. The vectorised functions equal the scalar ones element by element, and an independent NumPy
   route (scipy's matrix exponential of eq. (1), numpy's linear solve of eq. (8)).
3. Every bad input of tests/data/bad/ raises InputError with the CLI's message; from_dict names
   the JSON path, NaN included.
4. A long call releases the GIL: a second Python thread makes progress meanwhile.
5. Determinism: the same call twice, and the Monte Carlo over thread counts, give the same.
"""

import glob
import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import scipy.linalg

import massx

MASSX = os.environ["MASSX_CLI"]
ROOT = os.environ["MASSX_ROOT"]
CONFIGS = sorted(glob.glob(os.path.join(ROOT, "configs", "*.json")))
SCENARIOS = [c for c in CONFIGS if not os.path.basename(c).startswith("sweep-")]
GRIDS = [c for c in CONFIGS if os.path.basename(c).startswith("sweep-")]
BAD = os.path.join(ROOT, "tests", "data", "bad")


def cli(*args):
    return subprocess.run([MASSX, *map(str, args)], capture_output=True, text=True, timeout=900)


def error_line(stderr):
    """The CLI's message: 'massx: error: MSG' or, for an option CLI11 refuses, its first line."""
    for line in stderr.splitlines():
        if line.startswith("massx: error: "):
            return line[len("massx: error: "):]
    return stderr.splitlines()[0] if stderr else ""


FUNCTIONS = {"propagate": massx.propagate, "exchange": massx.exchange,
             "solve-drift-stop": massx.solve_drift_stop, "optimize": massx.optimize,
             "error-budget": massx.error_budget, "truth": massx.truth, "campaign": massx.campaign}


def call_from_words(words, scenario):
    """The Python call for CLI words (subcommand, its positionals, its options): --a-b V -> a_b=V."""
    sub, rest = words[0], list(words[1:])
    args = []
    if sub == "optimize":
        args.append(rest.pop(0))
    kwargs = {}
    flags = {"--both-closed", "--retarget"}
    while rest:
        w = rest.pop(0)
        key = w[2:].replace("-", "_")
        if w in flags:
            kwargs[key] = True
        elif w == "--dv":
            kwargs[key] = [typed(rest.pop(0)) for _ in range(3)]
        else:
            kwargs[key] = typed(rest.pop(0))
    return FUNCTIONS[sub](scenario, *args, **kwargs)


def typed(word):
    """A CLI word as the typed Python value a caller passes: int, float or str."""
    for kind in (int, float):
        try:
            return kind(word)
        except ValueError:
            pass
    return word


def cli_argv(words, scenario_path):
    # the scenario goes after the subcommand's positionals (optimize's objective)
    k = 2 if words[0] == "optimize" else 1
    return words[:k] + [scenario_path] + words[k:]


def as_lists(report):
    """A Python report with its NumPy arrays back in the CLI's JSON shape."""
    r = dict(report)
    if isinstance(r.get("states"), dict):
        s = r["states"]
        r["states"] = [{"t": float(t), "position": p.tolist(), "velocity": v.tolist()}
                       for t, p, v in zip(s["t"], s["position"], s["velocity"])]
    return r


COMMANDS = [["propagate"], ["propagate", "--body", "catcher", "--step", "100"],
            ["exchange"], ["exchange", "--te", "1806", "--tm", "2424"],
            ["solve-drift-stop"], ["solve-drift-stop", "--roots", "5"], ["solve-drift-stop", "--both-closed"],
            ["optimize", "closest"], ["optimize", "min-dv"], ["optimize", "min-time"],
            ["error-budget", "--samples", "2000"], ["error-budget", "--plan", "drift-stop", "--samples", "2000"],
            ["error-budget", "--plan", "min-dv", "--samples", "2000", "--seed", "7"],
            ["truth", "--plan", "drift-stop", "--retarget"], ["truth", "--gravity", "two-body"],
            ["exchange", "--safety-revs", "2.5"], ["solve-drift-stop", "--roots", "2", "--safety-revs", "3"],
            ["optimize", "min-dv", "--safety-revs", "1"], ["truth", "--plan", "min-dv", "--safety-revs", "4"],
            ["campaign"]]


@pytest.mark.parametrize("config", SCENARIOS, ids=os.path.basename)
@pytest.mark.parametrize("words", COMMANDS, ids=" ".join)
def test_function_is_the_cli(config, words):
    c = cli(*cli_argv(words, config), "--json")
    sc = massx.Scenario.load(config)
    if c.returncode == 0:
        assert as_lists(call_from_words(words, sc)) == json.loads(c.stdout)
    elif c.returncode == 1:
        with pytest.raises(massx.NoAnswer) as e:
            call_from_words(words, sc)
        assert e.value.reason in c.stderr
        expected = json.loads(c.stdout) if c.stdout.strip() else None
        assert (None if e.value.report is None else as_lists(e.value.report)) == expected
    else:
        assert c.returncode == 2, c.stderr
        with pytest.raises(massx.InputError) as e:
            call_from_words(words, sc)
        assert str(e.value) == error_line(c.stderr)


def test_every_subcommand_is_compared():
    """cli_sweep_test.py's subcommands, all here."""
    assert {w[0] for w in COMMANDS} == set(FUNCTIONS)
    help_text = cli("--help").stdout
    for name in FUNCTIONS:
        assert name in help_text


def test_every_command_of_the_table_has_a_function():
    """The command table is the list: each of its commands is a function here, and the sweep
    refuses a name that is not in it."""
    names = massx._commands()
    assert "sweep" in names and len(names) == len(set(names)) == len(FUNCTIONS) + 1
    for name in names:
        assert callable(getattr(massx, name.replace("-", "_"))), name
    assert set(names) - {"sweep"} == set(FUNCTIONS)
    grid = {"base": os.path.join(ROOT, "configs", "paper-3.json"), "command": ["exchang"],
            "axes": [{"pointer": "/payload/mass", "values": [0.5]}]}
    with pytest.raises(massx.InputError, match="not a massx command"):
        massx.sweep(grid)


def test_option_errors_are_the_clis():
    sc_path = os.path.join(ROOT, "configs", "paper-3.json")
    sc = massx.Scenario.load(sc_path)
    for words in (["exchange", "--te", "nan"], ["solve-drift-stop", "--roots", "0"],
                  ["optimize", "fastest"], ["error-budget", "--plan", "cheapest"],
                  ["propagate", "--body", "payload"], ["propagate", "--step", "-1"]):
        c = cli(*cli_argv(words, sc_path), "--json")
        assert c.returncode == 2, words
        with pytest.raises(massx.InputError) as e:
            call_from_words(words, sc)
        assert str(e.value) == error_line(c.stderr), words
    with pytest.raises(massx.InputError, match="--te"):
        massx.exchange(sc, te=float("nan"))


def test_trajectory_is_the_clis_file(tmp_path):
    cfg = os.path.join(ROOT, "configs", "paper-3.json")
    path = tmp_path / "t.csv"
    assert cli("exchange", cfg, "--te", 1806, "--tm", 2424, "--trajectory", path).returncode == 0
    rows = [l.split(",") for l in path.read_text().splitlines() if l and not l.startswith(("#", "t,"))]
    r = massx.exchange(massx.Scenario.load(cfg), te=1806, tm=2424, trajectory=True)
    traj = r.pop("trajectory")
    assert r == json.loads(cli("exchange", cfg, "--te", 1806, "--tm", 2424, "--json").stdout)
    assert list(traj) == ["thrower", "payload", "catcher", "relative"]
    for body, a in traj.items():
        mine = [x for x in rows if x[1] == body]
        assert len(mine) == len(a["t"]) > 10
        assert np.array_equal(a["t"], [float(x[0]) for x in mine])
        assert np.array_equal(np.hstack([a["position"], a["velocity"]]), [[float(v) for v in x[2:]] for x in mine])
    # a file name writes the file as --trajectory does
    mine = tmp_path / "mine.csv"
    massx.exchange(massx.Scenario.load(cfg), te=1806, tm=2424, trajectory=str(mine))
    assert mine.read_text() == path.read_text()


TRAJECTORY_CASES = [
    ("solve-drift-stop", "paper-3.json", [], {}),
    ("optimize", "paper-3.json", ["min-dv"], {}),
    ("truth", "paper-2.1-iss.json", ["--plan", "drift-stop", "--retarget"], {"plan": "drift-stop", "retarget": True}),
    ("campaign", "campaign-reshape.json", [], {}),
    ("campaign", "campaign-keep.json", [], {}),
]


@pytest.mark.parametrize("sub,cfg,words,kwargs", TRAJECTORY_CASES, ids=lambda v: str(v))
def test_every_trajectory_is_the_clis_file(sub, cfg, words, kwargs, tmp_path):
    """trajectory=True gives the arrays of the rows the CLI's --trajectory file holds, for every
    subcommand that writes one (a keep's rows: the relative position, no body column)."""
    cfg = os.path.join(ROOT, "configs", cfg)
    path = tmp_path / "t.csv"
    argv = [sub] + (words[:1] if sub == "optimize" else []) + [cfg] + (words if sub != "optimize" else [])
    assert cli(*argv, "--trajectory", path).returncode == 0
    lines = path.read_text().splitlines()
    header = next(l for l in lines if l.startswith("t,"))
    rows = [l.split(",") for l in lines if l and not l.startswith(("#", "t,"))]
    if not header.startswith("t,body,"):
        rows = [[x[0], "relative"] + x[1:] + ["0", "0", "0"] for x in rows]
    args = words[:1] if sub == "optimize" else []
    traj = FUNCTIONS[sub](massx.Scenario.load(cfg), *args, trajectory=True, **kwargs)["trajectory"]
    assert list(traj) == list(dict.fromkeys(x[1] for x in rows))
    for body, a in traj.items():
        mine = [x for x in rows if x[1] == body]
        assert len(mine) == len(a["t"]) > 10
        assert np.array_equal(a["t"], [float(x[0]) for x in mine])
        assert np.array_equal(np.hstack([a["position"], a["velocity"]]), [[float(v) for v in x[2:]] for x in mine])


def sweep_grid(grid_path, tmp_path, shard):
    out = tmp_path / (os.path.basename(grid_path) + ".cli.jsonl")
    c = cli("sweep", grid_path, "--shard", f"{shard[0]}/{shard[1]}", "--jobs", 2, "--out", out)
    assert c.returncode == 0, c.stderr
    return [json.loads(l) for l in out.read_text().splitlines()]


@pytest.mark.parametrize("grid", GRIDS, ids=os.path.basename)
def test_sweep_is_the_clis(grid, tmp_path):
    shard = (3, 25)  # a block of 25 points of the 625: the whole grid is the CLI tests' job
    rows = massx.sweep(grid, shard=shard, jobs=2)
    assert len(rows) == 25
    assert rows == sweep_grid(grid, tmp_path, shard)
    # a dict grid is the same grid (its relative base resolved as the file's)
    with open(grid) as f:
        g = json.load(f)
    if isinstance(g["base"], str) and not os.path.isabs(g["base"]):
        g["base"] = os.path.join(os.path.dirname(grid), g["base"])
    tmp = tmp_path / "g.json"
    tmp.write_text(json.dumps(g))
    assert massx.sweep(g, shard=shard, jobs=1) == sweep_grid(str(tmp), tmp_path, shard)


# ---- vectorised against scalar, and against an independent route -----------------------------

def frames_of(config):
    """The scenario in each of the three frames (vectors rotated by hand: docs/cli.md "Frames")."""
    with open(config) as f:
        d = json.load(f)
    assert d.get("frame", "paper") == "paper"
    out = {"paper": massx.Scenario.from_dict(d)}
    # paper (x along, y normal, z radial) -> rsw (radial, along, normal), lvlh (along, -normal, -radial)
    maps = {"rsw": lambda v: [v[2], v[0], v[1]], "lvlh": lambda v: [v[0], -v[1], -v[2]]}
    for name, f in maps.items():
        e = json.loads(json.dumps(d))
        e["frame"] = name
        for body in ("thrower", "catcher"):
            for k in ("position", "velocity"):
                if k in e.get(body, {}):
                    e[body][k] = f(e[body][k])
        e.pop("errors", None)  # covariances would need rotating too; not used here
        out[name] = massx.Scenario.from_dict(e)
    return out


@pytest.mark.parametrize("config", SCENARIOS, ids=os.path.basename)
def test_throw_dv_is_exchange_element_by_element(config):
    for frame, sc in frames_of(config).items():
        per = 2 * np.pi / sc.mean_motion
        te = sc.epoch + np.array([0.0, 0.1, 0.37, 0.8]) * per
        tm = te[:, None] + np.array([0.05, 0.3, 0.71, 1.4]) * per  # broadcast: (4, 4)
        dv, status = massx.throw_dv(sc, te[:, None], tm, status=True)
        assert dv.shape == (4, 4, 3) and status.shape == (4, 4)
        for i in range(4):
            for j in range(4):
                r = massx.exchange(sc, te=te[i], tm=tm[i, j])
                assert massx.THROW_STATUS[status[i, j]] == r["throw"]["status"]
                assert dv[i, j].tolist() == r["throw"]["dv"], (frame, i, j)
        # the same throw in another frame is the same vector, rotated
        if frame == "rsw":
            paper = massx.throw_dv(frames_of(config)["paper"], te[:, None], tm)
            assert np.allclose(dv, paper[..., [2, 0, 1]], rtol=1e-13, atol=1e-15)


def test_throw_dv_no_throw_is_nan_with_its_status():
    sc = massx.Scenario.load(os.path.join(ROOT, "configs", "paper-2.1.json"))
    per = 2 * np.pi / sc.mean_motion
    dv, status = massx.throw_dv(sc, [0.0, 100.0], [0.0, 100.0 + per], status=True)
    assert np.isnan(dv[0]).all() and massx.THROW_STATUS[status[0]] == "nonpositive_flight_time"
    assert massx.THROW_STATUS[status[1]] == "in_plane_singular" and np.isnan(dv[1]).all()
    with pytest.raises(massx.NoAnswer, match="singular"):
        massx.exchange(sc, te=100.0, tm=100.0 + per)
    with pytest.raises(massx.InputError, match="t_m"):
        massx.throw_dv(sc, [0.0], [np.inf])


def system_matrix(w):
    """Eq. (1) written again: x'' = -2w z', y'' = -w^2 y, z'' = 2w x' + 3w^2 z."""
    f = np.zeros((6, 6))
    f[0:3, 3:6] = np.eye(3)
    f[3, 5] = -2 * w
    f[4, 1] = -w * w
    f[5, 3] = 2 * w
    f[5, 2] = 3 * w * w
    return f


def test_cw_stm_is_the_matrix_exponential_and_the_scalar():
    w = 0.0011
    tau = np.array([[-3000.0, -1.0, 0.0], [0.5, 1806.0, 5712.0 * 3]])
    phi = massx.cw_stm(tau, w)
    assert phi.shape == (2, 3, 6, 6)
    for idx in np.ndindex(tau.shape):
        assert np.array_equal(phi[idx], massx.cw_stm(tau[idx], w))
        ref = scipy.linalg.expm(system_matrix(w) * tau[idx])
        assert np.allclose(phi[idx], ref, rtol=1e-9, atol=1e-9 * max(1.0, abs(tau[idx])))
    x0 = np.array([242.0, 67.0, 62.0, -0.1254, 0.11, 0.11])
    x = massx.cw_propagate(x0, tau, w)
    assert np.allclose(x, phi @ x0, rtol=1e-14, atol=1e-12)


@pytest.mark.parametrize("config", SCENARIOS, ids=os.path.basename)
def test_states_are_propagates(config):
    sc = massx.Scenario.load(config)
    for body in ("thrower", "catcher"):
        r = massx.propagate(sc, body=body, step=97.5)
        s = r["states"]
        x = massx.states(sc, s["t"], body)
        assert np.array_equal(x[:, :3], s["position"]) and np.array_equal(x[:, 3:], s["velocity"])


def omega_of(d):
    """The scenario's mean motion: given, or sqrt(mu / r^3) of its radius (Earth's mu by default)."""
    o = d["orbit"]
    return o["mean_motion"] if "mean_motion" in o else np.sqrt(o.get("mu", 3.986004418e14) / o["radius"] ** 3)


def throw_dv_numpy(d, te, tm):
    """Eq. (8) by another route: expm STM, numpy's solve; paper frame, dict scenario."""
    w = omega_of(d)
    f = system_matrix(w)
    t0 = d.get("epoch", 0)
    xt = np.array(d["thrower"]["position"] + d["thrower"]["velocity"], float)
    c = d.get("catcher", {})
    xc = np.array(c.get("position", [0, 0, 0]) + c.get("velocity", [0, 0, 0]), float)
    out = []
    for e, m in zip(te, tm):
        a = scipy.linalg.expm(f * (e - t0)) @ xt
        b = scipy.linalg.expm(f * (e - t0)) @ xc
        phi = scipy.linalg.expm(f * (m - e))
        vs = np.linalg.solve(phi[:3, 3:], (phi @ b)[:3] - phi[:3, :3] @ a[:3])
        out.append(vs - a[3:])
    return np.array(out)


@pytest.mark.parametrize("config", SCENARIOS, ids=os.path.basename)
def test_throw_dv_by_an_independent_route(config):
    with open(config) as f:
        d = json.load(f)
    sc = massx.Scenario.from_dict(d)
    rng = np.random.default_rng(1220202343)
    per = 2 * np.pi / sc.mean_motion
    te = sc.epoch + rng.uniform(0, 2 * per, 200)
    tm = te + rng.uniform(0.02, 1.9, 200) * per
    dv = massx.throw_dv(sc, te, tm)
    ref = throw_dv_numpy(d, te, tm)
    scale = np.abs(ref).max(axis=1, keepdims=True)
    assert np.all(np.abs(dv - ref) <= 1e-7 * scale), np.abs(dv - ref).max()


@pytest.mark.parametrize("config", SCENARIOS, ids=os.path.basename)
def test_drift_stop_dvx_over_payload_mass(config):
    with open(config) as f:
        d = json.load(f)
    sc = massx.Scenario.from_dict(d)
    masses = np.array([[0.25, 1.0], [2.0, 7.5]])
    v = massx.drift_stop_dvx(sc, masses)
    assert v.shape == masses.shape
    w = omega_of(d)
    c = d.get("catcher", {})
    mt, mc = d["thrower"]["mass"], c.get("mass", d["thrower"]["mass"])
    c1 = lambda pos, vel: vel[0] / w + 2 * pos[2]  # eq. (4), C1 = x'/w + 2 z
    dc1 = c1(d["thrower"]["position"], d["thrower"]["velocity"]) - c1(c.get("position", [0, 0, 0]), c.get("velocity", [0, 0, 0]))
    for idx in np.ndindex(masses.shape):
        e = json.loads(json.dumps(d))
        e["payload"]["mass"] = float(masses[idx])
        one = massx.Scenario.from_dict(e)
        assert v[idx] == massx.drift_stop_dvx(one)
        m = masses[idx]
        assert v[idx] == pytest.approx(w * mt * mc * dc1 / (m * (mt + mc + m)), rel=1e-12)
        # the drift-stop roots throw exactly that along-track velocity
        try:
            r = massx.solve_drift_stop(one, roots=1)
        except massx.NoAnswer:
            continue
        assert r["solutions"][0]["dv"][0] == pytest.approx(v[idx], rel=1e-6, abs=1e-9)
    with pytest.raises(massx.InputError, match="payload.mass"):
        massx.drift_stop_dvx(sc, [1.0, -1.0])


# ---- scenarios and bad input -----------------------------------------------------------------

def manifest():
    with open(os.path.join(BAD, "manifest.txt")) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                name, cmd, code, _ = [p.strip() for p in line.split("|", 3)]
                yield name, cmd.split(), int(code)


@pytest.mark.parametrize("name,words,code", list(manifest()), ids=lambda x: x if isinstance(x, str) else "")
def test_bad_input_raises_the_clis_message(name, words, code):
    path = os.path.join(BAD, name)
    c = cli(*cli_argv(words, path), "--json")
    assert c.returncode == code
    if code == 0:  # a case the manifest keeps to show it is accepted
        assert as_lists(call_from_words(words, massx.Scenario.load(path))) == json.loads(c.stdout)
        return
    if code == 1:
        with pytest.raises(massx.NoAnswer) as e:
            call_from_words(words, massx.Scenario.load(path))
        assert e.value.reason in c.stderr
        return
    with pytest.raises(massx.InputError) as e:
        call_from_words(words, massx.Scenario.load(path))
    assert str(e.value) == error_line(c.stderr)
    # the same document as a dict, where JSON text gives one: the same message, its source named
    def no_literal(name):
        raise ValueError(f"{name}: not JSON")

    try:
        with open(path) as f:
            d = json.load(f, parse_constant=no_literal)
    except (ValueError, RecursionError):
        return  # malformed, a bare NaN, or too deep: only a file can say that
    if any(s in str(e.value) for s in ("duplicate key", "nesting deeper", "not a finite double")):
        return
    with pytest.raises(massx.InputError) as e2:
        call_from_words(words, massx.Scenario.from_dict(d, source=path))
    assert str(e2.value) == str(e.value)


def test_from_dict_names_the_path():
    with open(os.path.join(ROOT, "configs", "paper-2.1.json")) as f:
        d = json.load(f)
    for path, value, what in [("/payload/mass", float("nan"), "finite"), ("/thrower/velocity/1", float("inf"), "finite"),
                              ("/payload/mass", -1.0, "positive"), ("/thrower/mas", 20, 'did you mean "mass"')]:
        e = json.loads(json.dumps(d))
        *parents, key = path.strip("/").split("/")
        node = e
        for p in parents:
            node = node[int(p)] if isinstance(node, list) else node[p]
        node[int(key) if isinstance(node, list) else key] = value
        with pytest.raises(massx.InputError) as err:
            massx.Scenario.from_dict(e, source="mine")
        msg = str(err.value)
        assert msg.startswith("mine: ") and path in msg and what in msg, msg
    with pytest.raises(massx.InputError, match="no such file|cannot"):
        massx.Scenario.load(os.path.join(ROOT, "configs", "no-such.json"))


@pytest.mark.parametrize("config", SCENARIOS, ids=os.path.basename)
def test_to_dict_round_trip(config):
    sc = massx.Scenario.load(config)
    with open(config) as f:
        assert sc.to_dict() == json.load(f)
    again = massx.Scenario.from_dict(sc.to_dict(), source=config)
    assert massx.exchange(again, te=10, tm=900) == massx.exchange(sc, te=10, tm=900)
    assert sc.name == again.name and sc.mean_motion == again.mean_motion


# ---- the GIL and determinism -----------------------------------------------------------------

def progress_during(call):
    """Iterations a second Python thread makes during call(), against its rate alone."""
    count = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            count[0] += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        time.sleep(0.2)  # the thread alone: its rate
        c0, t0 = count[0], time.perf_counter()
        time.sleep(0.2)
        idle_rate = (count[0] - c0) / (time.perf_counter() - t0)
        c0, t0 = count[0], time.perf_counter()
        call()
        busy, seconds = count[0] - c0, time.perf_counter() - t0
    finally:
        stop.set()
        t.join()
    return busy / (idle_rate * seconds), seconds


def long_enough(make_call, size, seconds=0.3, limit=None):
    """A call of at least `seconds`: size doubled from a short run (up to limit)."""
    while True:
        call = make_call(size)
        t0 = time.perf_counter()
        call()
        if time.perf_counter() - t0 >= seconds or size == limit:
            return call
        size = size * 2 if limit is None else min(size * 2, limit)


P21 = os.path.join(ROOT, "configs", "paper-2.1.json")


def test_long_calls_release_the_gil(tmp_path):
    sc = massx.Scenario.load(P21)
    with open(P21) as f:
        d = json.load(f)
    per = 2 * np.pi / d["orbit"]["mean_motion"]

    def wide(periods):  # optimize over a search window of that many periods
        e = json.loads(json.dumps(d))
        e["search"] = {"t_e": [0, periods * per], "flight_time": [0, periods * per], "max_throw_speed": 3}
        one = massx.Scenario.from_dict(e)
        return lambda: massx.optimize(one, "min-dv")

    calls = {
        "error_budget": long_enough(lambda n: lambda: massx.error_budget(sc, plan="drift-stop", samples=n, threads=1), 5000),
        "optimize": long_enough(wide, 1, limit=100),
        "sweep": long_enough(lambda n: lambda: massx.sweep(
            {"base": P21, "command": ["optimize", "min-dv"],
             "axes": [{"pointer": "/payload/mass", "linspace": [0.5, 2, n]}]}, jobs=1), 4),
        "throw_dv": long_enough(lambda n: lambda: massx.throw_dv(sc, np.zeros(n), np.linspace(100, 5000, n)), 10000),
    }
    for name, call in calls.items():
        share, seconds = progress_during(call)
        # holding the GIL, the thread would run only in the switch intervals (5 ms) at either end
        assert seconds > 0.05, (name, seconds)
        assert share > 0.1, f"{name}: the other thread ran {share:.0%} of its rate during {seconds:.2f} s"


def test_deterministic():
    sc = massx.Scenario.load(P21)
    a = massx.error_budget(sc, plan="drift-stop", samples=20000, threads=1)
    b = massx.error_budget(sc, plan="drift-stop", samples=20000, threads=3)
    assert a == b
    assert massx.optimize(sc, "min-dv") == massx.optimize(sc, "min-dv")
    te = np.linspace(0, 5000, 1000)
    assert np.array_equal(massx.throw_dv(sc, te, te + 2000), massx.throw_dv(sc, te, te + 2000))


@pytest.mark.parametrize("example", ["paper_figure.py", "mass_study.py"])
def test_examples_run(example, tmp_path):
    out = tmp_path / "figure.png"
    p = subprocess.run([sys.executable, os.path.join(ROOT, "examples", example), str(out)],
                       capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    assert out.stat().st_size > 10000
    if example == "paper_figure.py":
        assert "s = 4.4386" in p.stdout  # the paper's first root, section 2.1


def test_stubs_name_what_the_module_has():
    import ast
    import inspect

    with open(os.path.join(ROOT, "python", "massx.pyi")) as f:
        tree = ast.parse(f.read())
    stubbed = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stubbed.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            stubbed.add(node.target.id)
    public = {n for n in dir(massx) if not n.startswith("_")} | {"__version__"}
    assert public <= stubbed, public - stubbed
    # every function documents itself, with its units where it has numbers
    for name in public:
        obj = getattr(massx, name)
        if callable(obj) and not inspect.isclass(obj):
            assert obj.__doc__ and len(obj.__doc__) > 80, name


def test_truth_dv_flies_the_retargeted_throw_as_the_cli_does():
    # issue 23: the corrected throw fed back as dv reproduces the retargeted flight, and Python
    # and the CLI report the same flight (every body's state at the throw and the catch)
    path = os.path.join(ROOT, "configs", "paper-2.1-iss.json")
    sc = massx.Scenario.load(path)
    rt = massx.truth(sc, plan="drift-stop", retarget=True)
    r = rt["retarget"]
    assert rt["flight"]["plan"] == "retargeted" and rt["flight"]["payload"] == "caught"
    given = massx.truth(sc, te=r["t_e"], tm=r["t_m"], dv=r["dv"])
    c = cli("truth", path, "--te", repr(r["t_e"]), "--tm", repr(r["t_m"]), "--dv", *map(repr, r["dv"]), "--json")
    assert c.returncode == 0, c.stderr
    assert given == json.loads(c.stdout)
    assert given["flight"]["events"] == rt["flight"]["events"]
    assert abs(given["truth"]["miss_norm"] - r["miss_norm"]) < 1e-9
    assert abs(given["truth"]["drift_per_rev"] - r["drift_per_rev"]) < 1e-9
    # the CW plan in truth misses: the payload is lost, in Python as on the command line
    plan = massx.truth(sc, plan="drift-stop")
    assert plan["truth"]["captured"] is False and plan["truth"]["payload"] == "lost"
    with pytest.raises(massx.InputError, match="--dv"):
        massx.truth(sc, te=0.0, tm=8000.0, dv=[0.1, 0.2])
    with pytest.raises(massx.InputError, match="--plan"):
        massx.truth(sc, plan="drift-stop", dv=[0.1, 0.2, 0.3])


def test_exchange_dv_is_the_cli():
    path = os.path.join(ROOT, "configs", "paper-2.1.json")
    sc = massx.Scenario.load(path)
    dv = [x + 0.01 for x in massx.exchange(sc)["throw"]["dv"]]
    c = cli("exchange", path, "--dv", *map(repr, dv), "--json")
    assert c.returncode == 0, c.stderr
    got = massx.exchange(sc, dv=dv)
    assert got == json.loads(c.stdout)
    assert got["throw"]["aimed"] is False and got["throw"]["payload"] == "lost"


def test_every_reported_throw_carries_its_conditioning():
    """Issue 25 item 11: Python's reports carry the conditioning block (sigma_max of Phi_rv by
    numpy's SVD of the closed-form CW block, paper frame) and the ill-conditioned warning."""
    path = os.path.join(ROOT, "tests", "data", "conditioning", "ill_conditioned.json")
    sc = massx.Scenario.load(path)
    rep = massx.solve_drift_stop(sc, roots=1)
    root, w = rep["solutions"][0], rep["mean_motion"]
    u = w * root["flight_time"]
    s, c = np.sin(u), np.cos(u)
    rv = np.array([[4 * s - 3 * u, 0, -2 * (1 - c)], [0, s, 0], [2 * (1 - c), 0, s]]) / w
    sv = np.linalg.svd(rv, compute_uv=False)
    assert root["conditioning"]["miss_per_dv"] == pytest.approx(sv[0], rel=1e-9)
    assert root["conditioning"]["ill_conditioned"] is True
    assert any(x["quantity"] == "ill_conditioned_throw" for x in rep["warnings"])
    assert massx.truth(sc, plan="drift-stop")["plan"]["conditioning"]["ill_conditioned"] is True
