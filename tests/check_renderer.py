#!/usr/bin/env python3
"""Issue 24: the renderer computes nothing. Fails if a rendering translation unit calls a root
finder, an integrator, an optimizer or another computation of a result.

Usage: check_renderer.py --nm NM --objects "a.o;b.o;..." [--units REGEX] [--require N]

--objects is a ;-separated list (CMake's $<TARGET_OBJECTS:massx_core>). The rendering units are
the objects whose file name matches --units (default: report.cpp.o and any render*.cpp.o); at
least --require of them (default 1) must be there, so that a renamed file cannot make the check
pass by checking nothing. For each one, `nm -C` lists the symbols it needs from elsewhere
(undefined) and the inline and template code it instantiated (weak); each is matched against
DENY below, built from lib/include/massx/*.hpp: the functions that search, integrate, optimise or
sample. What a renderer may use is not listed: the closed-form conversions (shape, period,
thrower_constants, from_paper, frame_name, to_string, explain, ...), fmt and nlohmann::json.

A call inlined entirely leaves no symbol; a function of massx_core defined in another file is
never inlined into report.cpp (no LTO), so every call to DENY's massx functions from a rendering
unit shows, as does any instantiated template of roots.hpp or Boost.Odeint.
"""

import argparse
import os
import re
import subprocess
import sys

# (qualified name, what it is) - the name before the argument list, template arguments removed
DENY = {}


def deny(what, *names):
    for n in names:
        DENY[n] = what


deny("root finder (roots.hpp)", "massx::find_roots", "massx::golden_section_min",
     "massx::refine_bracket", "massx::roots_of_samples", "massx::scan_roots")
deny("root finder (trig_forms.hpp)", "massx::flight_form_roots", "massx::flight_form_root_near",
     "massx::flight_form_extrema", "massx::sin_linear_roots", "massx::sin_linear_root_near",
     "massx::sin_linear_extrema")
deny("root finder (drift_stop.hpp)", "massx::solve_drift_stop", "massx::solve_both_closed",
     "massx::drift_stop_flights")
deny("safety scan (safety.hpp)", "massx::safety", "massx::passive_safety", "massx::closest_approach",
     "massx::min_thrower_catcher")
deny("safety scan (report.hpp, if defined elsewhere)", "massx::scenario_safety")
deny("integrator (truth_model.hpp)", "massx::fly", "massx::fly_with_stm")
deny("integrator (flight.hpp, truth.hpp, keep.hpp)", "massx::fly_plan", "massx::retarget",
     "massx::truth_drift", "massx::truth_min_distance", "massx::keep", "massx::fly_campaign_in_truth")
deny("optimizer (optimize.hpp, nlp.hpp, campaign.hpp)", "massx::optimize", "massx::evaluate",
     "massx::drift_stop_fitness", "massx::solve_local", "massx::reshape", "massx::fly_campaign",
     "massx::campaign_sensitivity", "massx::campaign_trajectory")
deny("error budget (error_budget.hpp)", "massx::error_budget", "massx::miss_ellipsoid",
     "massx::monte_carlo", "massx::plan_throw", "massx::timing_miss",
     "massx::paper_velocity_coefficients")
deny("sampling the motion (validity.hpp, exchange.hpp, cw.hpp)", "massx::cw_validity",
     "massx::max_distance_from_reference", "massx::max_distance_bound", "massx::exchange",
     "massx::exchange_trajectory", "massx::sample_trajectory", "massx::solve_throw")

# whole libraries: the optimizer and the integrator
DENY_PREFIXES = [
    ("nlopt_", "optimizer (NLopt)"),
    ("nlopt::", "optimizer (NLopt)"),
    ("boost::numeric::odeint::", "integrator (Boost.Odeint)"),
]


def qualified_name(demangled):
    """'massx::find_roots<F>(F const&, double)' -> 'massx::find_roots'; None for data symbols."""
    s = demangled
    for prefix in ("vtable for ", "typeinfo for ", "typeinfo name for ", "guard variable for "):
        if s.startswith(prefix):
            return None
    # drop template arguments, innermost first, so that (...) inside them does not count
    prev = None
    while prev != s:
        prev = s
        s = re.sub(r"<[^<>]*>", "", s)
    i = s.find("(")
    name = s[:i] if i >= 0 else s
    # a return type before the name (templates): "double massx::f" -> "massx::f"
    return name.split(" ")[-1] if " " in name and not name.startswith("operator") else name


def findings(nm, obj):
    """(symbol, why) for every denied symbol obj needs or instantiated."""
    out = subprocess.run([nm, "-C", obj], capture_output=True, text=True, check=True).stdout
    found = []
    for line in out.splitlines():
        m = re.match(r"^\s*(?:[0-9a-fA-F]+\s+)?([A-Za-z?])\s+(.*)$", line)
        if not m:
            continue
        kind, sym = m.group(1), m.group(2)
        if kind not in "UWVwvu":  # undefined, or weak (inline and template instantiations)
            continue
        why = None
        for prefix, what in DENY_PREFIXES:
            if sym.startswith(prefix) or re.search(r"\b" + re.escape(prefix), sym.split("(")[0]):
                why = what
        name = qualified_name(sym)
        if name in DENY:
            why = DENY[name]
        if why:
            found.append((sym, why))
    return sorted(set(found))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--nm", default="nm")
    ap.add_argument("--objects", required=True, help="a ;-separated list of object files")
    ap.add_argument("--units", default=r"^(report|render[^/]*)\.cpp\.(o|obj)$")
    ap.add_argument("--require", type=int, default=1)
    a = ap.parse_args()
    objects = [o for o in a.objects.split(";") if o]
    units = [o for o in objects if re.search(a.units, os.path.basename(o))]
    if len(units) < a.require:
        print(f"check_renderer: {len(units)} rendering units among {len(objects)} objects "
              f"(matching {a.units}), expected at least {a.require}")
        return 1
    bad = 0
    for obj in units:
        if not os.path.exists(obj):
            print(f"check_renderer: {obj}: no such object (build the library first)")
            return 1
        fs = findings(a.nm, obj)
        shown = os.path.basename(obj)
        if not fs:
            print(f"{shown}: renders only")
        for sym, why in fs:
            print(f"{shown}: calls {sym}  [{why}]")
        bad += len(fs)
    if bad:
        print(f"check_renderer: {bad} calls from rendering units to computations (issue 24: the "
              "renderer computes nothing; compute in the library's run_*, render the result)")
        return 1
    print(f"check_renderer: ok ({len(units)} rendering units)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
